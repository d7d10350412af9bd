#include "texture/bake/dilate.h"

#include <cstdint>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"

namespace bake {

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
  for (size_t i = 0; i < n; ++i) result.unfilled_texels += filled[i] == 0;
  return result;
}

}  // namespace bake
