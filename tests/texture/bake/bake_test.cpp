#include "texture/bake/bake.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "tests/support/cut_cube.h"
#include "texture/atlas/pack_charts.h"
#include "texture/bake/mip_pyramid.h"
#include "texture/bake/rasterize.h"

namespace {

struct Baked {
  mesh::TriMesh mesh;
  atlas::PackResult pack;
  bake::RasterResult raster;
};

Baked packed_cube(int resolution, bool rotate, int padding) {
  Baked b;
  Eigen::MatrixXd UV;
  test_support::cut_cube(3, b.mesh, UV);
  atlas::PackOptions po;
  po.resolution = resolution;
  po.padding = padding;
  po.allow_rotation = rotate;
  b.pack = atlas::pack_charts(b.mesh, UV, po);
  bake::RasterOptions ro;
  ro.width = ro.height = resolution;
  b.raster = bake::rasterize(b.mesh.F, b.pack.UV, ro);
  return b;
}

// Independent route to a texel's surface point: locate the texel centre among all UV faces
// by brute force; returns the face and barycentrics (false if none contains it).
bool locate(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, const Eigen::Vector2d& p, int& face,
            Eigen::Vector3d& bary) {
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = UV.row(F(f, 0)), b = UV.row(F(f, 1)), c = UV.row(F(f, 2));
    const double area = mesh::signed_area_2d(a, b, c);
    if (area == 0.0) continue;
    const Eigen::Vector3d w(mesh::signed_area_2d(p, b, c) / area, mesh::signed_area_2d(a, p, c) / area,
                            mesh::signed_area_2d(a, b, p) / area);
    if (w.minCoeff() >= -1e-9) {
      face = f;
      bary = w;
      return true;
    }
  }
  return false;
}

Eigen::Vector3d point_at(const mesh::TriMesh& m, int f, const Eigen::Vector3d& w) {
  return w[0] * m.V.row(m.F(f, 0)).transpose() + w[1] * m.V.row(m.F(f, 1)).transpose() +
         w[2] * m.V.row(m.F(f, 2)).transpose();
}

TEST(Bake, CheckerMatchesDirectEvaluation) {
  const Baked b = packed_cube(128, true, 2);
  bake::CheckerOptions opt;
  opt.cell_size = 0.1;
  const io::Image img = bake::bake_checker(b.mesh, b.raster, opt);
  ASSERT_EQ(img.channels, 3);
  const double cell = 0.1 * mesh::bounding_box_diagonal(b.mesh);
  int compared = 0, even = 0, odd = 0;
  for (int y = 0; y < 128; y += 1) {
    for (int x = 0; x < 128; x += 1) {
      const size_t idx = static_cast<size_t>(y) * 128 + x;
      if (b.raster.face[idx] < 0) {
        EXPECT_EQ(img.pixels[idx * 3], 0.0f);
        continue;
      }
      int f;
      Eigen::Vector3d w;
      ASSERT_TRUE(locate(b.mesh.F, b.pack.UV, Eigen::Vector2d((x + 0.5) / 128, (y + 0.5) / 128), f, w));
      const Eigen::Vector3d d = (point_at(b.mesh, f, w) - Eigen::Vector3d(-1, -1, -1)) / cell;
      const Eigen::Vector3d frac = d - d.array().floor().matrix();
      if ((frac.array() < 1e-4).any() || (frac.array() > 1 - 1e-4).any()) continue;  // on a cell wall
      const long long parity = static_cast<long long>(std::floor(d.x()) + std::floor(d.y()) + std::floor(d.z()));
      const Eigen::Vector3f expected = (parity & 1) ? opt.color_odd : opt.color_even;
      for (int k = 0; k < 3; ++k) ASSERT_EQ(img.pixels[idx * 3 + k], expected[k]) << x << " " << y;
      ++compared;
      (parity & 1) ? ++odd : ++even;
    }
  }
  // The sides at x, y or z = -1 lie on cell walls (d = 0) and are skipped where ambiguous.
  EXPECT_GT(compared, 0.45 * b.raster.covered_texels);
  EXPECT_GT(even, compared / 4);
  EXPECT_GT(odd, compared / 4);
}

TEST(Bake, TextureSpaceCheckerHasTheCellSizeInTexels) {
  const Baked b = packed_cube(128, true, 2);
  bake::CheckerOptions opt;
  opt.space = bake::CheckerSpace::kTexture;
  opt.cell_size = 0.05;
  opt.texel_density = b.pack.texel_density;
  const io::Image img = bake::bake_checker(b.mesh, b.raster, opt);
  const double square = 0.05 * mesh::bounding_box_diagonal(b.mesh) * b.pack.texel_density;
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const size_t idx = static_cast<size_t>(y) * 128 + x;
      if (b.raster.face[idx] < 0) continue;
      const long long parity = static_cast<long long>(std::floor((x + 0.5) / square)) +
                               static_cast<long long>(std::floor((y + 0.5) / square));
      EXPECT_EQ(img.pixels[idx * 3], ((parity & 1) ? opt.color_odd : opt.color_even)[0]);
    }
  }
  opt.texel_density = 0.0;
  EXPECT_THROW(bake::bake_checker(b.mesh, b.raster, opt), mesh::InvalidInput);
}

TEST(Bake, VertexColorsInterpolateAffineColoursExactly) {
  Baked b = packed_cube(64, true, 2);
  const int nv = b.mesh.num_vertices();
  b.mesh.C.resize(nv, 4);
  auto colour = [](const Eigen::Vector3d& p) {
    return Eigen::Vector4d(0.5 + 0.3 * p.x(), 0.5 + 0.2 * p.y() - 0.1 * p.z(), 0.4 + 0.25 * p.z(), 0.6 + 0.3 * p.x());
  };
  for (int v = 0; v < nv; ++v) b.mesh.C.row(v) = colour(b.mesh.V.row(v).transpose()).transpose();
  bake::VertexColorOptions opt;
  opt.srgb = false;
  const io::Image lin = bake::bake_vertex_colors(b.mesh, b.raster, opt);
  const io::Image srgb = bake::bake_vertex_colors(b.mesh, b.raster, {});
  ASSERT_EQ(lin.channels, 4);
  double worst = 0.0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const size_t idx = static_cast<size_t>(y) * 64 + x;
      if (b.raster.face[idx] < 0) continue;
      int f;
      Eigen::Vector3d w;
      ASSERT_TRUE(locate(b.mesh.F, b.pack.UV, Eigen::Vector2d((x + 0.5) / 64, (y + 0.5) / 64), f, w));
      const Eigen::Vector4d c = colour(point_at(b.mesh, f, w));
      for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(lin.pixels[idx * 4 + k] - c[k]));
      const double enc = c[0] <= 0.0031308 ? 12.92 * c[0] : 1.055 * std::pow(c[0], 1 / 2.4) - 0.055;
      EXPECT_NEAR(srgb.pixels[idx * 4], enc, 1e-4);
      EXPECT_NEAR(srgb.pixels[idx * 4 + 3], c[3], 1e-4);  // alpha stays linear
    }
  }
  EXPECT_LT(worst, 1e-4);
  b.mesh.C.resize(0, 0);
  EXPECT_THROW(bake::bake_vertex_colors(b.mesh, b.raster, {}), mesh::InvalidInput);
}

TEST(Bake, StretchHeatmapMatchesClosedForm) {
  const Baked b = packed_cube(64, true, 2);
  const bake::HeatmapResult iso = bake::bake_stretch_heatmap(b.mesh, b.pack.UV, b.raster, {});
  EXPECT_LT((iso.face_stretch.array() - 1.0).abs().maxCoeff(), 1e-6);  // float UVs (glTF)
  for (int i = 0; i < 64 * 64; ++i) {
    if (b.raster.face[i] < 0) continue;
    EXPECT_EQ(iso.image.pixels[3 * i + 2], 1.0f);  // blue
    EXPECT_EQ(iso.image.pixels[3 * i + 0], 0.0f);
  }
  // Stretching u by 2: after area normalization s1 = sqrt 2, s2 = 1/sqrt 2, so the
  // texture->surface L2 stretch is sqrt((2 + 1/2) / 2).
  Eigen::MatrixXd UV = b.pack.UV;
  UV.col(0) *= 2.0;
  const bake::HeatmapResult st = bake::bake_stretch_heatmap(b.mesh, UV, b.raster, {});
  EXPECT_LT((st.face_stretch.array() - std::sqrt(1.25)).abs().maxCoeff(), 1e-6);
  EXPECT_THROW(bake::bake_stretch_heatmap(b.mesh, UV.leftCols(1), b.raster, {}), mesh::InvalidInput);
}

TEST(Bake, BilinearSamplingAndWrapModes) {
  io::Image img(4, 2, 1);
  img.pixels = {0, 1, 2, 3, 4, 5, 6, 7};
  using io::WrapMode;
  auto s = [&](double u, double v, WrapMode wu, WrapMode wv) {
    return bake::sample_bilinear(img, Eigen::Vector2d(u, v), wu, wv)[0];
  };
  const WrapMode R = WrapMode::kRepeat, C = WrapMode::kClampToEdge, M = WrapMode::kMirroredRepeat;
  EXPECT_FLOAT_EQ(s(0.625, 0.25, C, C), 2.0f);          // texel centre (2, 0)
  EXPECT_FLOAT_EQ(s(0.5, 0.5, C, C), 3.5f);             // between (1..2, 0..1)
  EXPECT_FLOAT_EQ(s(-0.7, 0.25, C, C), 0.0f);           // clamped to the edge
  EXPECT_FLOAT_EQ(s(1.7, 0.75, C, C), 7.0f);
  EXPECT_FLOAT_EQ(s(0.0, 0.25, R, C), 1.5f);            // wraps between texels 3 and 0
  for (double u : {0.1, 0.37, 0.9}) {
    for (double v : {0.2, 0.6}) {
      EXPECT_NEAR(s(u, v, R, R), s(u + 1, v - 3, R, R), 1e-5);
      EXPECT_NEAR(s(u, v, M, M), s(-u, -v, M, M), 1e-5);
      EXPECT_NEAR(s(u, v, M, M), s(2 - u, v, M, M), 1e-5);
    }
  }
  EXPECT_FLOAT_EQ(s(1.0, 0.25, M, C), 3.0f);  // mirrored: the edge texel repeats
}

// A trilinear lookup blends the bilinear lookups of its two levels by the lod's fraction,
// for images of up to 4 channels (values on the stack) and of more (on the heap).
TEST(Bake, TrilinearBlendsTheTwoLevelsForAnyChannelCount) {
  using io::WrapMode;
  for (int channels : {3, 6}) {
    io::Image img(8, 4, channels);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<float>((i * 37) % 11);
    const std::vector<io::Image> levels = bake::mip_pyramid(img, WrapMode::kRepeat, WrapMode::kClampToEdge);
    const Eigen::Vector2d uv(0.3, 0.55);
    const Eigen::VectorXf fine = bake::sample_bilinear(levels[1], uv, WrapMode::kRepeat, WrapMode::kClampToEdge);
    const Eigen::VectorXf coarse = bake::sample_bilinear(levels[2], uv, WrapMode::kRepeat, WrapMode::kClampToEdge);
    const Eigen::VectorXf blended = bake::sample_trilinear(levels, uv, 1.25, WrapMode::kRepeat, WrapMode::kClampToEdge);
    ASSERT_EQ(blended.size(), channels);
    for (int c = 0; c < channels; ++c) EXPECT_FLOAT_EQ(blended[c], 0.75f * fine[c] + 0.25f * coarse[c]) << c;
    EXPECT_NE(fine, coarse);
  }
}

TEST(Bake, TextureTransformFollowsTheExtension) {
  io::TextureTransform t;
  t.offset = Eigen::Vector2d(0.5, 0.0);
  t.rotation = mesh::kPi / 2;
  t.scale = Eigen::Vector2d(2.0, 3.0);
  // translation * rotation * scale: (1, 0) -> (2, 0) -> (0, -2) -> (0.5, -2).
  const Eigen::Vector2d a = bake::apply_texture_transform(t, Eigen::Vector2d(1.0, 0.0));
  EXPECT_NEAR(a.x(), 0.5, 1e-12);
  EXPECT_NEAR(a.y(), -2.0, 1e-12);
  const Eigen::Vector2d b = bake::apply_texture_transform(t, Eigen::Vector2d(0.0, 1.0));
  EXPECT_NEAR(b.x(), 3.5, 1e-12);
  EXPECT_NEAR(b.y(), 0.0, 1e-12);
}

TEST(Bake, TangentFramesFollowTheGltfConvention) {
  const Eigen::Vector3d p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0), n(0, 0, 1);
  // Unmirrored: uv = (x, 1 - y): T = +x, B = +y ("up" in the image).
  const Eigen::Matrix3d f = bake::uv_tangent_frame(p0, p1, p2, {0, 1}, {1, 1}, {0, 0}, n);
  EXPECT_TRUE(f.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  // Mirrored: uv = (1 - x, 1 - y): T = -x, B still points up the image: +y.
  const Eigen::Matrix3d m = bake::uv_tangent_frame(p0, p1, p2, {1, 1}, {0, 1}, {1, 0}, n);
  EXPECT_TRUE(m.col(0).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  EXPECT_TRUE(m.col(1).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  // Rotated UVs by 90 degrees: T turns with them.
  const Eigen::Matrix3d r = bake::uv_tangent_frame(p0, p1, p2, {0, 0}, {0, -1}, {1, 0}, n);
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  // Retargeting keeps the object-space normal.
  std::mt19937 rng(1);
  std::normal_distribution<double> N(0, 1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d q0(N(rng), N(rng), N(rng)), q1(N(rng), N(rng), N(rng)), q2(N(rng), N(rng), N(rng));
    const Eigen::Vector3d nrm = (q1 - q0).cross(q2 - q0).normalized();
    const Eigen::Matrix3d fo = bake::uv_tangent_frame(q0, q1, q2, {N(rng), N(rng)}, {N(rng), N(rng)}, {N(rng), N(rng)}, nrm);
    const Eigen::Matrix3d fn = bake::uv_tangent_frame(q0, q1, q2, {N(rng), N(rng)}, {N(rng), N(rng)}, {N(rng), N(rng)}, nrm);
    const Eigen::Vector3d nt = Eigen::Vector3d(0.3 * N(rng), 0.3 * N(rng), 1.0).normalized();
    const Eigen::Vector3d out = bake::retarget_tangent_normal(nt, fo, fn);
    EXPECT_NEAR(out.norm(), 1.0, 1e-12);
    EXPECT_LT(((fn * out).normalized() - (fo * nt).normalized()).norm(), 1e-9);
  }
}

// A smooth old texture g(u, v), periodic with period 1 (so REPEAT is seamless).
double g(const Eigen::Vector2d& uv, int c) {
  const double tau = 2 * mesh::kPi;
  return 0.5 + 0.3 * std::sin(tau * uv.x() + c) * std::cos(tau * uv.y() + 0.5 * c);
}

TEST(Bake, TransferReproducesTheOldTextureThroughTheNewUvs) {
  const Baked old_layout = packed_cube(256, false, 4);
  const Baked b = packed_cube(256, true, 2);
  // Old UVs per corner, with chart 0 mirrored and everything shifted by 0.25 (wrapping).
  Eigen::MatrixXd old_uv = bake::corner_values(b.mesh.F, old_layout.pack.UV);
  for (int f = 0; f < b.mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (old_layout.pack.face_chart[f] == 0) old_uv(3 * f + k, 0) = 1.0 - old_uv(3 * f + k, 0);
      old_uv(3 * f + k, 1) += 0.25;
    }
  }
  io::Image old_image(128, 128, 3);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      for (int c = 0; c < 3; ++c) old_image.at(x, y, c) = static_cast<float>(g({(x + 0.5) / 128, (y + 0.5) / 128}, c));
    }
  }
  const io::Image baked = bake::bake_transfer(b.mesh, b.pack.UV, old_uv, old_image, b.raster, {});
  double se = 0.0;
  long long n = 0;
  for (int y = 0; y < 256; y += 3) {
    for (int x = 0; x < 256; x += 3) {
      const size_t idx = static_cast<size_t>(y) * 256 + x;
      if (b.raster.face[idx] < 0) continue;
      int f;
      Eigen::Vector3d w;
      ASSERT_TRUE(locate(b.mesh.F, b.pack.UV, Eigen::Vector2d((x + 0.5) / 256, (y + 0.5) / 256), f, w));
      const Eigen::Vector2d uv = w[0] * old_uv.row(3 * f).transpose() + w[1] * old_uv.row(3 * f + 1).transpose() +
                                 w[2] * old_uv.row(3 * f + 2).transpose();
      for (int c = 0; c < 3; ++c) se += std::pow(baked.pixels[idx * 3 + c] - g(uv, c), 2);
      n += 3;
    }
  }
  ASSERT_GT(n, 1000);
  const double psnr = 10 * std::log10(1.0 / (se / n));
  std::printf("transfer PSNR %.1f dB\n", psnr);
  EXPECT_GT(psnr, 40.0);
  EXPECT_THROW(bake::bake_transfer(b.mesh, b.pack.UV, old_uv.topRows(3), old_image, b.raster, {}),
               mesh::InvalidInput);
}

// Two materials' faces baked into one image from one shared source give the whole bake's texels.
TEST(Bake, TransferIntoOneImageFromOneSourceEqualsTheWholeBake) {
  const Baked old_layout = packed_cube(256, false, 4);
  const Baked b = packed_cube(256, true, 2);
  const Eigen::MatrixXd old_uv = bake::corner_values(b.mesh.F, old_layout.pack.UV);
  io::Image old_image(128, 96, 3);
  for (int y = 0; y < old_image.height; ++y)
    for (int x = 0; x < old_image.width; ++x)
      for (int c = 0; c < 3; ++c) old_image.at(x, y, c) = static_cast<float>(g({(x + 0.5) / 128, (y + 0.5) / 96}, c));
  bake::TransferOptions options;
  options.wrap_u = io::WrapMode::kMirroredRepeat;
  const io::Image whole = bake::bake_transfer(b.mesh, b.pack.UV, old_uv, old_image, b.raster, options);
  const bake::TransferSource source = bake::transfer_source(old_image, options);
  ASSERT_EQ(source.levels.size(), 8u);  // 128 x 96 down to 1 x 1
  EXPECT_EQ(source.levels.back().width, 1);
  io::Image shared(b.raster.width, b.raster.height, 3);
  for (int half = 0; half < 2; ++half) {
    bake::TransferOptions part = options;
    part.faces.assign(b.mesh.num_faces(), 0);
    for (int f = half; f < b.mesh.num_faces(); f += 2) part.faces[f] = 1;
    bake::bake_transfer_into(b.mesh, b.pack.UV, old_uv, source, b.raster, part, shared);
  }
  long long chart_texels = 0;
  for (size_t i = 0; i < whole.pixels.size(); ++i) ASSERT_EQ(shared.pixels[i], whole.pixels[i]) << "at " << i;
  for (Eigen::Index i = 0; i < b.raster.face.size(); ++i) chart_texels += b.raster.face[i] >= 0;
  EXPECT_GT(chart_texels, 10000);
  io::Image wrong_size(b.raster.width, b.raster.height, 4);
  EXPECT_THROW(bake::bake_transfer_into(b.mesh, b.pack.UV, old_uv, source, b.raster, options, wrong_size),
               mesh::InvalidInput);
  EXPECT_THROW(bake::transfer_source(io::Image(), options), mesh::InvalidInput);
}

TEST(Bake, NormalMapTransferKeepsObjectSpaceNormals) {
  const Baked old_layout = packed_cube(128, false, 4);
  const Baked b = packed_cube(128, true, 2);
  Eigen::MatrixXd old_uv = bake::corner_values(b.mesh.F, old_layout.pack.UV);
  for (int f = 0; f < b.mesh.num_faces(); ++f) {  // mirror two charts of the old layout
    for (int k = 0; k < 3; ++k) {
      if (old_layout.pack.face_chart[f] < 2) old_uv(3 * f + k, 0) = 1.0 - old_uv(3 * f + k, 0);
    }
  }
  auto nt = [](const Eigen::Vector2d& uv) {
    const double tau = 2 * mesh::kPi;
    return Eigen::Vector3d(0.4 * std::sin(tau * uv.x()), 0.4 * std::cos(tau * uv.y()), 1.0).normalized();
  };
  io::Image old_image(128, 128, 3);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const Eigen::Vector3d n = nt({(x + 0.5) / 128, (y + 0.5) / 128});
      for (int c = 0; c < 3; ++c) old_image.at(x, y, c) = static_cast<float>(0.5 * (n[c] + 1));
    }
  }
  bake::TransferOptions opt;
  opt.values = bake::TransferValues::kTangentNormal;
  const io::Image baked = bake::bake_transfer(b.mesh, b.pack.UV, old_uv, old_image, b.raster, opt);
  double worst = 0.0, mean = 0.0;
  long long n = 0;
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const size_t idx = static_cast<size_t>(y) * 128 + x;
      if (b.raster.face[idx] < 0) continue;
      int f;
      Eigen::Vector3d w;
      ASSERT_TRUE(locate(b.mesh.F, b.pack.UV, Eigen::Vector2d((x + 0.5) / 128, (y + 0.5) / 128), f, w));
      const Eigen::Vector3d p0 = b.mesh.V.row(b.mesh.F(f, 0)), p1 = b.mesh.V.row(b.mesh.F(f, 1)),
                            p2 = b.mesh.V.row(b.mesh.F(f, 2));
      const Eigen::Vector3d fn = (p1 - p0).cross(p2 - p0).normalized();
      const Eigen::Vector2d o0 = old_uv.row(3 * f), o1 = old_uv.row(3 * f + 1), o2 = old_uv.row(3 * f + 2);
      const Eigen::Matrix3d frame_old = bake::uv_tangent_frame(p0, p1, p2, o0, o1, o2, fn);
      const Eigen::Matrix3d frame_new = bake::uv_tangent_frame(
          p0, p1, p2, b.pack.UV.row(b.mesh.F(f, 0)), b.pack.UV.row(b.mesh.F(f, 1)), b.pack.UV.row(b.mesh.F(f, 2)), fn);
      const Eigen::Vector3d expected = frame_old * nt(w[0] * o0 + w[1] * o1 + w[2] * o2);
      const Eigen::Vector3d decoded(2 * baked.pixels[idx * 3] - 1, 2 * baked.pixels[idx * 3 + 1] - 1,
                                    2 * baked.pixels[idx * 3 + 2] - 1);
      const Eigen::Vector3d got = frame_new * decoded.normalized();
      const double angle = std::atan2(got.cross(expected).norm(), got.dot(expected)) * 180 / mesh::kPi;
      worst = std::max(worst, angle);
      mean += angle;
      ++n;
    }
  }
  mean /= n;
  std::printf("normal transfer: mean %.3f, max %.3f degrees\n", mean, worst);
  EXPECT_LT(mean, 0.5);
  EXPECT_LT(worst, 3.0);
  // Copying the normal map instead (no re-expression) would be wrong by far more.
  const io::Image copied = bake::bake_transfer(b.mesh, b.pack.UV, old_uv, old_image, b.raster, {});
  double copied_mean = 0.0;
  long long m = 0;
  for (int i = 0; i < 128 * 128; ++i) {
    if (b.raster.face[i] < 0) continue;
    const Eigen::Vector3d a(copied.pixels[3 * i], copied.pixels[3 * i + 1], copied.pixels[3 * i + 2]);
    const Eigen::Vector3d c(baked.pixels[3 * i], baked.pixels[3 * i + 1], baked.pixels[3 * i + 2]);
    copied_mean += (a - c).norm();
    ++m;
  }
  EXPECT_GT(copied_mean / m, 0.05);
}


// High-frequency energy of the texels whose 4-neighbours are all covered: the mean squared
// difference between a texel and the mean of its 4-neighbours, over the channels.
double high_frequency_energy(const io::Image& image, const bake::RasterResult& raster) {
  double sum = 0.0;
  long long n = 0;
  const auto covered = [&](int x, int y) { return raster.face[static_cast<size_t>(y) * raster.width + x] >= 0; };
  for (int y = 1; y + 1 < image.height; ++y)
    for (int x = 1; x + 1 < image.width; ++x) {
      if (!covered(x, y) || !covered(x - 1, y) || !covered(x + 1, y) || !covered(x, y - 1) || !covered(x, y + 1)) continue;
      for (int c = 0; c < image.channels; ++c) {
        const double mean =
            0.25 * (image.at(x - 1, y, c) + image.at(x + 1, y, c) + image.at(x, y - 1, c) + image.at(x, y + 1, c));
        sum += std::pow(image.at(x, y, c) - mean, 2);
        ++n;
      }
    }
  return n ? sum / n : 0.0;
}

// A checker tiled 30 times over a square that gets 51 x 51 atlas texels (each atlas texel
// covers ~30 x 30 old texels): the footprint filter's bake has no more high-frequency energy
// than the exact box average over each texel's footprint (32 x 32 lookups); one bilinear
// lookup per texel aliases.
TEST(Bake, TiledTextureIsPrefiltered) {
  mesh::TriMesh square;
  square.V.resize(4, 3);
  square.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  square.F.resize(2, 3);
  square.F << 0, 1, 2, 0, 2, 3;
  const Eigen::MatrixXd new_uv = (square.V.leftCols(2).array() * 0.8 + 0.1).matrix();
  const Eigen::MatrixXd old_uv = bake::corner_values(square.F, square.V.leftCols(2) * 30.0);
  bake::RasterOptions raster_options;
  raster_options.width = raster_options.height = 64;
  const bake::RasterResult raster = bake::rasterize(square.F, new_uv, raster_options);
  io::Image checker(64, 64, 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) checker.at(x, y, c) = ((x / 8 + y / 8) % 2) ? 0.9f : 0.1f + 0.1f * c;

  const io::Image filtered = bake::bake_transfer(square, new_uv, old_uv, checker, raster, {});
  bake::TransferOptions naive_options;
  naive_options.max_samples = 0;
  const io::Image naive = bake::bake_transfer(square, new_uv, old_uv, checker, raster, naive_options);
  io::Image reference(64, 64, 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      Eigen::VectorXf sum = Eigen::VectorXf::Zero(3);
      for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
          // Atlas (x + s, y + t) -> square (X, Y) -> old UV 30 (X, Y).
          const Eigen::Vector2d atlas((x + (i + 0.5) / 32) / 64, (y + (j + 0.5) / 32) / 64);
          const Eigen::Vector2d old = (atlas.array() - 0.1) / 0.8 * 30.0;
          sum += bake::sample_bilinear(checker, old, io::WrapMode::kRepeat, io::WrapMode::kRepeat);
        }
      for (int c = 0; c < 3; ++c) reference.at(x, y, c) = sum[c] / 1024.0f;
    }
  const double e_filtered = high_frequency_energy(filtered, raster), e_naive = high_frequency_energy(naive, raster),
               e_reference = high_frequency_energy(reference, raster);
  std::printf("high-frequency energy: footprint %.3g, reference %.3g, one lookup %.3g\n", e_filtered, e_reference,
              e_naive);
  EXPECT_LE(e_filtered, e_reference);
  EXPECT_GT(e_naive, 20.0 * e_reference);
  // The same mean colour as the reference.
  double mean_filtered = 0.0, mean_reference = 0.0;
  for (size_t i = 0; i < filtered.pixels.size(); ++i)
    if (raster.face[i / 3] >= 0) mean_filtered += filtered.pixels[i], mean_reference += reference.pixels[i];
  EXPECT_NEAR(mean_filtered / raster.covered_texels / 3, mean_reference / raster.covered_texels / 3, 0.01);
}

}  // namespace
