#include "texture/bake/dilate.h"

#include <gtest/gtest.h>

#include <random>

#include "seams/mesh/errors.h"
#include "texture/bake/mip_pyramid.h"

namespace {

TEST(Dilate, FillsExactlyTheRingsAroundCharts) {
  const int W = 40, H = 30, rings = 4;
  std::mt19937 rng(3);
  Eigen::VectorXi face = Eigen::VectorXi::Constant(W * H, -1);
  io::Image img(W, H, 2);
  // Two blobs.
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      if ((x - 10) * (x - 10) + (y - 12) * (y - 12) < 20 || (x > 28 && x < 33 && y > 20 && y < 26)) {
        face[y * W + x] = 0;
        img.at(x, y, 0) = std::uniform_real_distribution<float>(0, 1)(rng);
        img.at(x, y, 1) = 0.25f;
      }
    }
  }
  bake::DilateOptions opt;
  opt.rings = rings;
  const bake::DilateResult r = bake::dilate(img, face, opt);
  // Brute force Chebyshev distance to the charts: filled iff 1 <= d <= rings.
  long long expected_filled = 0, expected_unfilled = 0;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      if (face[y * W + x] >= 0) {
        EXPECT_EQ(r.image.at(x, y, 0), img.at(x, y, 0));  // chart texels untouched
        continue;
      }
      int d = 1 << 20;
      for (int yy = 0; yy < H; ++yy) {
        for (int xx = 0; xx < W; ++xx) {
          if (face[yy * W + xx] >= 0) d = std::min(d, std::max(std::abs(xx - x), std::abs(yy - y)));
        }
      }
      if (d <= rings) {
        ++expected_filled;
        EXPECT_FLOAT_EQ(r.image.at(x, y, 1), 0.25f) << x << " " << y;  // a constant stays constant
        EXPECT_GT(r.image.at(x, y, 0), 0.0f);
      } else {
        ++expected_unfilled;
        EXPECT_EQ(r.image.at(x, y, 1), 0.0f);
      }
    }
  }
  EXPECT_EQ(r.filled_texels, expected_filled);
  EXPECT_EQ(r.unfilled_texels, expected_unfilled);
  EXPECT_EQ(r.rings, rings);
  // A first-ring texel is the mean of its chart neighbours: left of the square's row y = 23.
  const float mean = (img.at(29, 22, 0) + img.at(29, 23, 0) + img.at(29, 24, 0)) / 3.0f;
  EXPECT_FLOAT_EQ(r.image.at(28, 23, 0), mean);
}

TEST(Dilate, FillBackgroundReachesEveryTexel) {
  Eigen::VectorXi face = Eigen::VectorXi::Constant(64 * 8, -1);
  face[3] = 0;
  io::Image img(64, 8, 1);
  img.pixels[3] = 0.75f;
  bake::DilateOptions opt;
  opt.rings = 1;
  opt.fill_background = true;
  const bake::DilateResult r = bake::dilate(img, face, opt);
  EXPECT_EQ(r.unfilled_texels, 0);
  EXPECT_EQ(r.rings, 60);
  for (float v : r.image.pixels) EXPECT_FLOAT_EQ(v, 0.75f);
}

TEST(Dilate, ChartTexelsAreTheCoveredTexelsOfTheFacesAsked) {
  Eigen::VectorXi texel_face(6);
  texel_face << -1, 0, 1, 2, 1, -1;
  EXPECT_EQ(bake::chart_texels(texel_face), (std::vector<uint8_t>{0, 1, 1, 1, 1, 0}));
  const std::vector<uint8_t> faces = {1, 0, 1};  // face 1 left out
  EXPECT_EQ(bake::chart_texels(texel_face, &faces), (std::vector<uint8_t>{0, 1, 0, 1, 0, 0}));
}

TEST(Dilate, BadInputThrows) {
  io::Image img(4, 4, 1);
  EXPECT_THROW(bake::dilate(img, Eigen::VectorXi::Constant(15, -1), {}), mesh::InvalidInput);
  bake::DilateOptions opt;
  opt.rings = -1;
  EXPECT_THROW(bake::dilate(img, Eigen::VectorXi::Constant(16, -1), opt), mesh::InvalidInput);
}

// Two charts (red, blue squares) on a 64 x 48 image with empty space around: the gutter is the
// same as without push-pull, every other texel is filled, and every mip level down to 1 x 1
// holds mixtures of the two chart colours only (no background: r + b = 1, g = 0).
TEST(Dilate, PushPullFillsEveryMipLevelWithChartColours) {
  const int W = 64, H = 48;
  io::Image img(W, H, 3);
  Eigen::VectorXi face = Eigen::VectorXi::Constant(W * H, -1);
  for (int y = 10; y < 20; ++y)
    for (int x = 5; x < 15; ++x) face(y * W + x) = 0, img.at(x, y, 0) = 1.0f;
  for (int y = 30; y < 41; ++y)
    for (int x = 40; x < 57; ++x) face(y * W + x) = 1, img.at(x, y, 2) = 1.0f;
  bake::DilateOptions gutter_only;
  gutter_only.rings = 3;
  bake::DilateOptions full = gutter_only;
  full.push_pull = true;
  const bake::DilateResult a = bake::dilate(img, face, gutter_only), b = bake::dilate(img, face, full);
  EXPECT_GT(a.unfilled_texels, 0);
  EXPECT_EQ(b.unfilled_texels, 0);
  EXPECT_EQ(b.filled_texels, static_cast<long long>(W) * H - 10 * 10 - 11 * 17);
  for (int i = 0; i < W * H; ++i) {
    const bool near_chart = a.image.pixels[3 * i] + a.image.pixels[3 * i + 2] > 0.0f;
    if (near_chart) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(b.image.pixels[3 * i + c], a.image.pixels[3 * i + c]) << i;
    }
  }
  const auto levels = bake::mip_pyramid(b.image, io::WrapMode::kClampToEdge, io::WrapMode::kClampToEdge);
  EXPECT_EQ(levels.back().width, 1);
  for (const io::Image& level : levels)
    for (int y = 0; y < level.height; ++y)
      for (int x = 0; x < level.width; ++x) {
        EXPECT_NEAR(level.at(x, y, 0) + level.at(x, y, 2), 1.0f, 1e-5f) << level.width << " " << x << " " << y;
        EXPECT_EQ(level.at(x, y, 1), 0.0f);
      }
}

}  // namespace
