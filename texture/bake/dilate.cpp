#include "texture/bake/dilate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/huge_pages.h"

namespace bake {
namespace {

constexpr int kBandRows = 32;  // rows per parallel work item of the border search

// One push-pull level: values (premultiplied by weight) and weights (0 or 1 after normalizing).
struct Level {
  int width = 0, height = 0;
  std::vector<float> value;  // width * height * C
  std::vector<uint8_t> known;
};

// A level's arrays, owned elsewhere: the finest level is the image and its filled flags
// themselves, so the fill needs no copy of the atlas.
struct LevelView {
  int width = 0, height = 0;
  float* value = nullptr;
  uint8_t* known = nullptr;
};

LevelView view(Level& level) { return {level.width, level.height, level.value.data(), level.known.data()}; }

// The next coarser level: each texel the mean of the known texels of its 2 x 2 block.
Level push(const LevelView& up, int C) {
  Level down;
  down.width = (up.width + 1) / 2;
  down.height = (up.height + 1) / 2;
  mesh::assign_advised(down.value, static_cast<size_t>(down.width) * down.height * C, 0.0f);
  mesh::assign_advised(down.known, static_cast<size_t>(down.width) * down.height, uint8_t{0});
  tbb::parallel_for(0, down.height, [&](int y) {
    // Plain pointers: through the vectors every store would reload them (they may alias).
    const float* up_value = up.value;
    const uint8_t* up_known = up.known;
    float* value = down.value.data() + static_cast<size_t>(y) * down.width * C;
    uint8_t* known = down.known.data() + static_cast<size_t>(y) * down.width;
    for (int x = 0; x < down.width; ++x) {
      size_t taps[4];  // the known texels of the block, in row order
      int count = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int ux = 2 * x + dx, uy = 2 * y + dy;
          if (ux >= up.width || uy >= up.height) continue;
          const size_t j = static_cast<size_t>(uy) * up.width + ux;
          if (up_known[j]) taps[count++] = j;
        }
      if (count == 0) continue;
      known[x] = 1;
      for (int c = 0; c < C; ++c) {
        float sum = 0.0f;
        for (int k = 0; k < count; ++k) sum += up_value[taps[k] * C + c];
        value[x * C + c] = sum / static_cast<float>(count);
      }
    }
  });
  return down;
}

// The unknown texels of `up` take their parent's value in the (complete) coarser level:
// piecewise constant, which PNG's row filters compress to almost nothing, and every mip level
// the viewer builds still averages chart colours only.
void pull(const LevelView& up, const Level& down, int C) {
  tbb::parallel_for(0, up.height, [&](int y) {
    for (int x = 0; x < up.width; ++x) {
      const size_t i = static_cast<size_t>(y) * up.width + x;
      if (up.known[i]) continue;
      const size_t parent = static_cast<size_t>(y / 2) * down.width + x / 2;
      std::copy_n(down.value.begin() + parent * C, C, up.value + i * C);
      up.known[i] = 1;
    }
  });
}

// Fills every texel whose filled flag is 0, in place (the flags end up all 1); returns how
// many were filled.
long long push_pull_fill(io::Image& image, std::vector<uint8_t>& filled) {
  const int C = image.channels;
  if (std::find(filled.begin(), filled.end(), 1) == filled.end()) return 0;  // nothing to spread
  const long long count = std::count(filled.begin(), filled.end(), 0);
  if (count == 0) return 0;
  const LevelView finest{image.width, image.height, image.pixels.data(), filled.data()};
  std::vector<Level> coarser;  // half the size each, down to 1 x 1
  for (LevelView up = finest; up.width > 1 || up.height > 1; up = view(coarser.back()))
    coarser.push_back(push(up, C));
  for (size_t l = coarser.size(); l-- > 0;) pull(l == 0 ? finest : view(coarser[l - 1]), coarser[l], C);
  return count;
}


// The filled texels with an empty 8-neighbour, in index order: the first ring grows from
// these only, the others have no empty neighbour to fill. Row bands in parallel.
std::vector<int> chart_border(const std::vector<uint8_t>& filled, int W, int H) {
  const int bands = (H + kBandRows - 1) / kBandRows;
  std::vector<std::vector<int>> found(bands);
  tbb::parallel_for(0, bands, [&](int b) {
    std::vector<uint8_t> empty_column(W);  // an empty texel in rows y-1..y+1 of column x
    for (int y = b * kBandRows; y < std::min(H, (b + 1) * kBandRows); ++y) {
      const uint8_t* row = filled.data() + static_cast<size_t>(y) * W;
      // Outside the image nothing is empty: a missing row stands in as the row itself.
      const uint8_t* above = y > 0 ? row - W : row;
      const uint8_t* below = y + 1 < H ? row + W : row;
      for (int x = 0; x < W; ++x) empty_column[x] = !above[x] || !row[x] || !below[x];
      for (int x = 0; x < W; ++x) {
        if (!row[x]) continue;
        if (empty_column[x] || (x > 0 && empty_column[x - 1]) || (x + 1 < W && empty_column[x + 1]))
          found[b].push_back(y * W + x);
      }
    }
  });
  std::vector<int> border;
  for (const std::vector<int>& f : found) border.insert(border.end(), f.begin(), f.end());
  return border;
}

// The empty 8-neighbours of the frontier, marked 2 (filled by the ring being grown).
void next_ring(const std::vector<int>& frontier, int W, int H, std::vector<uint8_t>& filled, std::vector<int>& ring) {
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
}

// Each ring texel takes the mean of its 8-neighbours filled by earlier rings (filled == 1);
// the ring's own texels are marked 2 while it runs, so the values do not depend on the
// visiting order.
void fill_ring(const std::vector<int>& ring, std::vector<uint8_t>& filled, io::Image& image) {
  const int W = image.width, H = image.height, C = image.channels;
  std::vector<float> values(ring.size() * C, 0.0f);
  std::vector<float> sum(C);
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
        for (int c = 0; c < C; ++c) sum[c] += image.pixels[j * C + c];
        ++count;
      }
    }
    for (int c = 0; c < C; ++c) values[r * C + c] = sum[c] / static_cast<float>(count);
  }
  for (size_t r = 0; r < ring.size(); ++r) {
    const size_t j = static_cast<size_t>(ring[r]);
    filled[j] = 1;
    for (int c = 0; c < C; ++c) image.pixels[j * C + c] = values[r * C + c];
  }
}

void check_dilate(const io::Image& image, size_t texels, const DilateOptions& options) {
  const int W = image.width, H = image.height, C = image.channels;
  const size_t n = static_cast<size_t>(W) * H;
  if (texels != n || image.pixels.size() != n * C) {
    throw mesh::InvalidInput("dilate: the chart mask has " + std::to_string(texels) +
                              " entries and the image " + std::to_string(image.pixels.size()) +
                              " values, expected " + std::to_string(n) + " texels of " +
                              std::to_string(W) + "x" + std::to_string(H) + "x" +
                              std::to_string(C));
  }
  if (options.rings < 0) {
    throw mesh::InvalidInput("dilate: rings = " + std::to_string(options.rings) + " < 0");
  }
}

}  // namespace

std::vector<uint8_t> chart_texels(const Eigen::VectorXi& texel_face, const std::vector<uint8_t>* faces) {
  std::vector<uint8_t> filled;
  mesh::assign_advised(filled, texel_face.size(), uint8_t{0});
  tbb::parallel_for(tbb::blocked_range<size_t>(0, filled.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) filled[i] = texel_face[i] >= 0 && (!faces || (*faces)[texel_face[i]]);
  });
  return filled;
}

DilateResult dilate(io::Image image, const Eigen::VectorXi& texel_face, const DilateOptions& options) {
  check_dilate(image, static_cast<size_t>(texel_face.size()), options);
  return dilate(std::move(image), chart_texels(texel_face), options);
}

DilateResult dilate(io::Image image, std::vector<uint8_t> filled, const DilateOptions& options) {
  check_dilate(image, filled.size(), options);
  DilateResult result;
  std::vector<int> frontier = chart_border(filled, image.width, image.height);
  std::vector<int> ring;
  while (!frontier.empty() && (options.fill_background || result.rings < options.rings)) {
    next_ring(frontier, image.width, image.height, filled, ring);
    if (ring.empty()) break;
    fill_ring(ring, filled, image);
    result.filled_texels += static_cast<long long>(ring.size());
    ++result.rings;
    frontier.swap(ring);
  }
  const long long pulled = options.push_pull ? push_pull_fill(image, filled) : 0;
  result.filled_texels += pulled;
  if (pulled == 0) result.unfilled_texels = std::count(filled.begin(), filled.end(), 0);
  result.image = std::move(image);
  return result;
}

}  // namespace bake
