#include "texture/bake/dilate.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"

namespace bake {
namespace {

// One push-pull level: values (premultiplied by weight) and weights (0 or 1 after normalizing).
struct Level {
  int width = 0, height = 0;
  std::vector<float> value;  // width * height * C
  std::vector<uint8_t> known;
};

// The next coarser level: each texel the mean of the known texels of its 2 x 2 block.
Level push(const Level& up, int C) {
  Level down;
  down.width = (up.width + 1) / 2;
  down.height = (up.height + 1) / 2;
  down.value.assign(static_cast<size_t>(down.width) * down.height * C, 0.0f);
  down.known.assign(static_cast<size_t>(down.width) * down.height, 0);
  std::vector<float> sum(C);
  for (int y = 0; y < down.height; ++y)
    for (int x = 0; x < down.width; ++x) {
      std::fill(sum.begin(), sum.end(), 0.0f);
      int count = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int ux = 2 * x + dx, uy = 2 * y + dy;
          if (ux >= up.width || uy >= up.height) continue;
          const size_t j = static_cast<size_t>(uy) * up.width + ux;
          if (!up.known[j]) continue;
          for (int c = 0; c < C; ++c) sum[c] += up.value[j * C + c];
          ++count;
        }
      if (count == 0) continue;
      const size_t i = static_cast<size_t>(y) * down.width + x;
      down.known[i] = 1;
      for (int c = 0; c < C; ++c) down.value[i * C + c] = sum[c] / static_cast<float>(count);
    }
  return down;
}

// The unknown texels of `up` take their parent's value in the (complete) coarser level:
// piecewise constant, which PNG's row filters compress to almost nothing, and every mip level
// the viewer builds still averages chart colours only.
void pull(Level& up, const Level& down, int C) {
  for (int y = 0; y < up.height; ++y)
    for (int x = 0; x < up.width; ++x) {
      const size_t i = static_cast<size_t>(y) * up.width + x;
      if (up.known[i]) continue;
      const size_t parent = static_cast<size_t>(y / 2) * down.width + x / 2;
      std::copy_n(down.value.begin() + parent * C, C, up.value.begin() + i * C);
      up.known[i] = 1;
    }
}

// Fills every texel whose filled flag is 0; returns how many were filled.
long long push_pull_fill(io::Image& image, const std::vector<uint8_t>& filled) {
  const int C = image.channels;
  std::vector<Level> levels(1);
  levels[0].width = image.width;
  levels[0].height = image.height;
  levels[0].value = image.pixels;
  levels[0].known.resize(filled.size());
  for (size_t i = 0; i < filled.size(); ++i) levels[0].known[i] = filled[i] != 0;
  if (std::find(filled.begin(), filled.end(), 1) == filled.end()) return 0;  // nothing to spread
  while (levels.back().width > 1 || levels.back().height > 1) levels.push_back(push(levels.back(), C));
  for (size_t l = levels.size() - 1; l > 0; --l) pull(levels[l - 1], levels[l], C);
  long long count = 0;
  for (size_t i = 0; i < filled.size(); ++i) count += filled[i] == 0;
  image.pixels = std::move(levels[0].value);
  return count;
}

}  // namespace

DilateResult dilate(const io::Image& image, const Eigen::VectorXi& texel_face,
                    const DilateOptions& options) {
  const int W = image.width, H = image.height, C = image.channels;
  const size_t n = static_cast<size_t>(W) * H;
  if (static_cast<size_t>(texel_face.size()) != n || image.pixels.size() != n * C) {
    throw mesh::InvalidInput("dilate: texel_face has " + std::to_string(texel_face.size()) +
                              " entries and the image " + std::to_string(image.pixels.size()) +
                              " values, expected " + std::to_string(n) + " texels of " +
                              std::to_string(W) + "x" + std::to_string(H) + "x" +
                              std::to_string(C));
  }
  if (options.rings < 0) {
    throw mesh::InvalidInput("dilate: rings = " + std::to_string(options.rings) + " < 0");
  }
  DilateResult result;
  result.image = image;
  std::vector<uint8_t> filled(n, 0);
  std::vector<int> frontier;
  for (size_t i = 0; i < n; ++i) filled[i] = texel_face[i] >= 0;
  // The first ring grows from the filled texels next to an empty one only: the others have
  // no empty neighbour to fill.
  for (size_t i = 0; i < n; ++i) {
    if (!filled[i]) continue;
    const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
    bool edge = false;
    for (int dy = -1; dy <= 1 && !edge; ++dy)
      for (int dx = -1; dx <= 1 && !edge; ++dx) {
        const int nx = x + dx, ny = y + dy;
        edge = nx >= 0 && ny >= 0 && nx < W && ny < H && !filled[static_cast<size_t>(ny) * W + nx];
      }
    if (edge) frontier.push_back(static_cast<int>(i));
  }
  // Each ring only reads texels filled by earlier rings (filled == 1), and marks its own
  // texels 2 while it runs, so the values do not depend on the visiting order.
  std::vector<int> ring;
  std::vector<float> values;
  std::vector<float> sum(C);
  while (!frontier.empty() && (options.fill_background || result.rings < options.rings)) {
    ring.clear();
    for (int i : frontier) {
      const int x = i % W, y = i / W;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
          const size_t j = static_cast<size_t>(ny) * W + nx;
          if (filled[j]) continue;
          filled[j] = 2;
          ring.push_back(static_cast<int>(j));
        }
      }
    }
    if (ring.empty()) break;
    values.assign(ring.size() * C, 0.0f);
    for (size_t r = 0; r < ring.size(); ++r) {
      const int x = ring[r] % W, y = ring[r] / W;
      std::fill(sum.begin(), sum.end(), 0.0f);
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
          const size_t j = static_cast<size_t>(ny) * W + nx;
          if (filled[j] != 1) continue;
          for (int c = 0; c < C; ++c) sum[c] += result.image.pixels[j * C + c];
          ++count;
        }
      }
      for (int c = 0; c < C; ++c) values[r * C + c] = sum[c] / static_cast<float>(count);
    }
    for (size_t r = 0; r < ring.size(); ++r) {
      const size_t j = static_cast<size_t>(ring[r]);
      filled[j] = 1;
      for (int c = 0; c < C; ++c) result.image.pixels[j * C + c] = values[r * C + c];
    }
    result.filled_texels += static_cast<long long>(ring.size());
    ++result.rings;
    frontier.swap(ring);
  }
  const long long pulled = options.push_pull ? push_pull_fill(result.image, filled) : 0;
  result.filled_texels += pulled;
  if (pulled == 0)
    for (size_t i = 0; i < n; ++i) result.unfilled_texels += filled[i] == 0;
  return result;
}

}  // namespace bake
