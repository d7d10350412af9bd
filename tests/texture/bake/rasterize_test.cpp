#include "texture/bake/rasterize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "seams/mesh/errors.h"

namespace {

// Grid mesh in UV with vertex columns/rows at the given texel coordinates (converted to
// [0,1] for a size x size atlas), interior vertices jittered by up to `jitter` texels, or
// snapped to texel centres when snap is set (so many centres lie exactly on edges and
// vertices).
void grid_in_texels(const std::vector<double>& xs, int size, double jitter, bool snap, unsigned seed,
                    Eigen::MatrixXi& F, Eigen::MatrixXd& UV) {
  const int n = static_cast<int>(xs.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-jitter, jitter);
  UV.resize(n * n, 2);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      double x = xs[i], y = xs[j];
      const bool interior = i > 0 && j > 0 && i < n - 1 && j < n - 1;
      if (interior) {
        x += U(rng), y += U(rng);
        if (snap) x = std::floor(x) + 0.5, y = std::floor(y) + 0.5;
      }
      UV.row(j * n + i) << x / size, y / size;
    }
  }
  F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      // Alternate the diagonal so both diagonal directions occur.
      if ((i + j) % 2) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
  }
}

// Texel centres strictly inside [lo, hi]^2 (texel coordinates).
long long centres_inside(double lo, double hi) {
  long long n = 0;
  for (int i = 0; i < 64; ++i) n += (i + 0.5 > lo && i + 0.5 < hi);
  return n * n;
}

TEST(Rasterize, SharedEdgesCoverEachCentreExactlyOnce) {
  // Outer boundary between centres; interior grid lines through centres and jittered ones.
  const std::vector<double> xs = {3.3, 8.5, 12.5, 20.5, 28.5, 36.5, 44.5, 52.5, 60.7};
  for (const bool snap : {true, false}) {
    for (unsigned seed = 0; seed < 5; ++seed) {
      Eigen::MatrixXi F;
      Eigen::MatrixXd UV;
      grid_in_texels(xs, 64, 1.5, snap, seed, F, UV);
      bake::RasterOptions opt;
      opt.width = opt.height = 64;
      const bake::RasterResult r = bake::rasterize(F, UV, opt);
      EXPECT_EQ(r.overlapping_texels, 0) << "snap " << snap << " seed " << seed;
      EXPECT_EQ(r.covered_texels, centres_inside(3.3, 60.7)) << "snap " << snap << " seed " << seed;
    }
  }
}

TEST(Rasterize, FanAroundATexelCentreCoversItOnce) {
  // 12 triangles meeting at the texel centre (16.5, 16.5), spokes through other centres.
  const int spokes = 12;
  Eigen::MatrixXd UV(spokes + 1, 2);
  UV.row(0) << 16.5 / 32, 16.5 / 32;
  for (int k = 0; k < spokes; ++k) {
    const double a = 2 * 3.14159265358979 * k / spokes;
    UV.row(k + 1) << (16.5 + std::round(10 * std::cos(a))) / 32, (16.5 + std::round(10 * std::sin(a))) / 32;
  }
  Eigen::MatrixXi F(spokes, 3);
  for (int k = 0; k < spokes; ++k) F.row(k) << 0, k + 1, (k + 1) % spokes + 1;
  bake::RasterOptions opt;
  opt.width = opt.height = 32;
  const bake::RasterResult r = bake::rasterize(F, UV, opt);
  EXPECT_EQ(r.overlapping_texels, 0);
  EXPECT_GE(r.face[16 * 32 + 16], 0);
  // Each triangle's area sum equals the polygon area; covered count is close to it.
  double area = 0.0;
  for (int k = 0; k < spokes; ++k) {
    const Eigen::Vector2d a = UV.row(F(k, 1)) - UV.row(0), b = UV.row(F(k, 2)) - UV.row(0);
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x()) * 32 * 32;
  }
  EXPECT_NEAR(static_cast<double>(r.covered_texels), area, 0.15 * area);
}

TEST(Rasterize, BarycentricsReconstructTheTexelCentre) {
  Eigen::MatrixXi F;
  Eigen::MatrixXd UV;
  grid_in_texels({0.7, 10.2, 21.9, 30.3, 40.8, 47.1}, 48, 2.0, false, 9, F, UV);
  bake::RasterOptions opt;
  opt.width = opt.height = 48;
  const bake::RasterResult r = bake::rasterize(F, UV, opt);
  double worst = 0.0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 48; ++x) {
      const int idx = y * 48 + x, f = r.face[idx];
      if (f < 0) continue;
      Eigen::Vector2d p = Eigen::Vector2d::Zero();
      double sum = 0.0;
      const Eigen::Vector3f b = r.bary(idx);
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(b[k], -1e-6);
        p += b[k] * UV.row(F(f, k)).transpose();
        sum += b[k];
      }
      EXPECT_NEAR(sum, 1.0, 1e-5);
      worst = std::max(worst, (p * 48 - Eigen::Vector2d(x + 0.5, y + 0.5)).norm());
    }
  }
  EXPECT_LT(worst, 0.01);  // texels; vertices snap to 1/256 texel
}

TEST(Rasterize, WindingDoesNotMatterAndRunsAreIdentical) {
  Eigen::MatrixXi F;
  Eigen::MatrixXd UV;
  grid_in_texels({1.2, 30.5, 70.5, 100.5, 127.4}, 128, 6.0, true, 4, F, UV);
  bake::RasterOptions opt;
  opt.width = opt.height = 128;
  const bake::RasterResult a = bake::rasterize(F, UV, opt);
  Eigen::MatrixXi Fr = F;
  Fr.col(1).swap(Fr.col(2));
  const bake::RasterResult b = bake::rasterize(Fr, UV, opt);
  EXPECT_TRUE((a.face.array() == b.face.array()).all());
  EXPECT_EQ(a.overlapping_texels, 0);
  EXPECT_EQ(b.overlapping_texels, 0);
  const bake::RasterResult c = bake::rasterize(F, UV, opt);
  EXPECT_TRUE((a.face.array() == c.face.array()).all());
  for (size_t idx = 0; idx < static_cast<size_t>(a.face.size()); ++idx) {
    if (a.face[idx] < 0) continue;
    // Corner 1 and 2 swapped: their barycentrics swap.
    EXPECT_LT(std::abs(a.bary(idx)[1] - b.bary(idx)[2]), 1e-6);
    EXPECT_EQ(a.bary(idx), c.bary(idx));
  }
}

TEST(Rasterize, OverlapIsCountedAndLowestFaceWins) {
  // Two overlapping triangles whose edges pass through no texel centre.
  Eigen::MatrixXd UV(5, 2);
  UV << 0.01, 0.0, 1.0, 0.0, 0.01, 0.97, 0.02, 0.013, 1.0, 0.98;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 3, 1, 4;
  bake::RasterOptions opt;
  opt.width = opt.height = 16;
  const bake::RasterResult r = bake::rasterize(F, UV, opt);
  auto inside = [&](int f, const Eigen::Vector2d& p) {
    double s[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = UV.row(F(f, k)), b = UV.row(F(f, (k + 1) % 3));
      s[k] = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    }
    return (s[0] > 0 && s[1] > 0 && s[2] > 0) || (s[0] < 0 && s[1] < 0 && s[2] < 0);
  };
  long long expected = 0, covered = 0;
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      const Eigen::Vector2d p((x + 0.5) / 16, (y + 0.5) / 16);
      const bool in0 = inside(0, p), in1 = inside(1, p);
      expected += in0 && in1;
      covered += in0 || in1;
      EXPECT_EQ(r.face[y * 16 + x], in0 ? 0 : in1 ? 1 : -1) << x << " " << y;
    }
  }
  EXPECT_GT(expected, 20);
  EXPECT_EQ(r.overlapping_texels, expected);
  EXPECT_EQ(r.covered_texels, covered);
}

TEST(Rasterize, ClipsAndSkipsDegenerate) {
  Eigen::MatrixXd UV(4, 2);
  UV << -1, -1, 3, -1, -1, 3, 0.5, 0.5;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 3, 3, 3;  // covers the whole image; a point triangle
  bake::RasterOptions opt;
  opt.width = 8;
  opt.height = 4;
  const bake::RasterResult r = bake::rasterize(F, UV, opt);
  EXPECT_EQ(r.covered_texels, 32);
  EXPECT_TRUE((r.face.array() == 0).all());
}

TEST(Rasterize, BadInputThrows) {
  Eigen::MatrixXd UV(3, 2);
  UV << 0, 0, 1, 0, 0, 1;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 3;
  EXPECT_THROW(bake::rasterize(F, UV, {}), mesh::InvalidInput);
  F << 0, 1, 2;
  bake::RasterOptions opt;
  opt.width = 0;
  EXPECT_THROW(bake::rasterize(F, UV, opt), mesh::InvalidInput);
  UV(1, 0) = std::nan("");
  EXPECT_THROW(bake::rasterize(F, UV, {}), mesh::InvalidInput);
  EXPECT_THROW(bake::rasterize(F, Eigen::MatrixXd::Zero(3, 3), {}), mesh::InvalidInput);
}

}  // namespace

TEST(Rasterize, FanOfThinTrianglesCostsItsAreaNotItsBoxes) {
  // 100,000 wedges around the atlas centre: scanning each bounding box was ~10^10 texel tests.
  // Every centre inside the polygon is covered once, none outside.
  const int n = 100000, size = 2048;
  const double r = 0.45;
  Eigen::MatrixXd UV(n + 1, 2);
  UV.row(0) << 0.5, 0.5;
  for (int i = 0; i < n; ++i) UV.row(i + 1) << 0.5 + r * std::cos(2 * M_PI * i / n), 0.5 + r * std::sin(2 * M_PI * i / n);
  Eigen::MatrixXi F(n, 3);
  for (int i = 0; i < n; ++i) F.row(i) << 0, i + 1, (i + 1) % n + 1;
  bake::RasterOptions options;
  options.width = options.height = size;
  const bake::RasterResult result = bake::rasterize(F, UV, options);
  EXPECT_EQ(result.overlapping_texels, 0);
  // Centres strictly inside the circle's inscribed polygon, counted directly (the polygon is
  // within 1e-6 texels of the circle, so only centres that close could differ).
  long long inside = 0;
  const double R = r * size * std::cos(M_PI / n);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) inside += std::hypot(x + 0.5 - size / 2.0, y + 0.5 - size / 2.0) < R;
  EXPECT_NEAR(static_cast<double>(result.covered_texels), static_cast<double>(inside), 8.0);
}
