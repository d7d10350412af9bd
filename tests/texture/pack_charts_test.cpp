#include "texture/pack_charts.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "seams/errors.h"
#include "seams/geometry.h"
#include "seams/mesh.h"
#include "seams/shapes.h"
#include "texture/rasterize.h"

namespace {

// A planar grid chart in 3D: nx x ny cells of size h, cells with drop(i, j) removed, placed in
// the plane z = z0 and rotated by a random rotation in 3D. Its input UV is the in-plane
// coordinate (isometric), rotated by `uv_angle` and scaled by `uv_scale` (which the packer must
// normalize away), appended to mesh / UV.
template <class Drop>
void append_grid_chart(seams::TriMesh& mesh, Eigen::MatrixXd& UV, int nx, int ny, double h,
                       double uv_angle, double uv_scale, std::mt19937& rng, Drop drop) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  const Eigen::Vector3d t(10 * U(rng), 10 * U(rng), 10 * U(rng));
  const Eigen::Rotation2Dd ruv(uv_angle);
  const int base = mesh.num_vertices();
  const int nv = (nx + 1) * (ny + 1);
  Eigen::MatrixXd V(base + nv, 3);
  V.topRows(base) = mesh.V;
  Eigen::MatrixXd UV2(base + nv, 2);
  UV2.topRows(base) = UV;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector2d q(i * h, j * h);
      V.row(base + j * (nx + 1) + i) = (R * Eigen::Vector3d(q.x(), q.y(), 0.0) + t).transpose();
      UV2.row(base + j * (nx + 1) + i) = (uv_scale * (ruv * q)).transpose();
    }
  }
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (drop(i, j)) continue;
      const int a = base + j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  }
  Eigen::MatrixXi F(mesh.num_faces() + static_cast<int>(faces.size()), 3);
  F.topRows(mesh.num_faces()) = mesh.F;
  for (size_t k = 0; k < faces.size(); ++k) F.row(mesh.num_faces() + k) = faces[k].transpose();
  // Unused vertices (of dropped cells) are allowed; they keep UV 0.
  mesh.V = V;
  mesh.F = F;
  UV = UV2;
}

// Many random charts: rectangles of random aspect, L shapes, rings (with a hole), diagonal
// strips; random UV rotation and scale.
void random_charts(int count, unsigned seed, seams::TriMesh& mesh, Eigen::MatrixXd& UV) {
  std::mt19937 rng(seed);
  mesh = seams::TriMesh();
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  std::uniform_int_distribution<int> size(1, 12), kind(0, 3);
  std::uniform_real_distribution<double> angle(0.0, 2 * seams::kPi), logscale(-2.0, 2.0),
      cell(0.05, 0.3);
  for (int c = 0; c < count; ++c) {
    const int nx = size(rng), ny = size(rng), k = kind(rng);
    const double a = angle(rng), s = std::exp(logscale(rng)), h = cell(rng);
    switch (k) {
      case 0:
        append_grid_chart(mesh, UV, nx, ny, h, a, s, rng, [](int, int) { return false; });
        break;
      case 1:  // L shape
        append_grid_chart(mesh, UV, nx + 2, ny + 2, h, a, s, rng,
                          [&](int i, int j) { return i > (nx + 2) / 2 && j > (ny + 2) / 2; });
        break;
      case 2:  // frame with a hole
        append_grid_chart(mesh, UV, nx + 3, ny + 3, h, a, s, rng, [&](int i, int j) {
          return i > 0 && j > 0 && i < nx + 2 && j < ny + 2;
        });
        break;
      default:  // staircase strip
        append_grid_chart(mesh, UV, nx + 4, nx + 4, h, a, s, rng,
                          [&](int i, int j) { return std::abs(i - j) > 1; });
        break;
    }
  }
}

// The charts of a cut grid: a 40 x 40 grid split into Voronoi pieces around random seeds,
// every piece with its own copy of its vertices (a cut mesh); UV = planar (x, y).
void voronoi_pieces(int pieces, unsigned seed, seams::TriMesh& cut, Eigen::MatrixXd& UV) {
  const int n = 40;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Eigen::Vector2d> seeds(pieces);
  for (auto& s : seeds) s = Eigen::Vector2d(U(rng), U(rng));
  const int nv = (n + 1) * (n + 1);
  auto pos = [&](int v) { return Eigen::Vector2d((v % (n + 1)) / double(n), (v / (n + 1)) / double(n)); };
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> piece;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      for (const Eigen::Vector3i& f : {Eigen::Vector3i(a, b, d), Eigen::Vector3i(a, d, c)}) {
        const Eigen::Vector2d centre = (pos(f[0]) + pos(f[1]) + pos(f[2])) / 3.0;
        int best = 0;
        for (int s = 1; s < pieces; ++s) {
          if ((seeds[s] - centre).squaredNorm() < (seeds[best] - centre).squaredNorm()) best = s;
        }
        faces.push_back(f);
        piece.push_back(best);
      }
    }
  }
  std::vector<int> copy(static_cast<size_t>(nv) * pieces, -1);
  std::vector<Eigen::Vector2d> verts;
  cut.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int& id = copy[static_cast<size_t>(piece[f]) * nv + faces[f][k]];
      if (id < 0) {
        id = static_cast<int>(verts.size());
        verts.push_back(pos(faces[f][k]));
      }
      cut.F(static_cast<int>(f), k) = id;
    }
  }
  cut.V.resize(static_cast<int>(verts.size()), 3);
  UV.resize(static_cast<int>(verts.size()), 2);
  for (size_t v = 0; v < verts.size(); ++v) {
    cut.V.row(v) << verts[v].x(), verts[v].y(), 0.0;
    UV.row(v) = verts[v].transpose();
  }
}

// Texel chart map of the packed UVs (texel centres, -1 empty).
Eigen::VectorXi chart_map(const seams::TriMesh& mesh, const texture::PackResult& pack, int res,
                          long long* overlapping) {
  texture::RasterOptions ro;
  ro.width = ro.height = res;
  const texture::RasterResult r = texture::rasterize(mesh.F, pack.UV, ro);
  *overlapping = r.overlapping_texels;
  Eigen::VectorXi map = r.face;
  for (Eigen::Index i = 0; i < map.size(); ++i) map[i] = map[i] >= 0 ? pack.face_chart[map[i]] : -1;
  return map;
}

// Smallest Chebyshev gap (empty texels in between) between texels of different charts, capped
// at cap + 1.
int min_chart_gap(const Eigen::VectorXi& map, int res, int cap) {
  int best = cap + 1;
  for (int y = 0; y < res; ++y) {
    for (int x = 0; x < res; ++x) {
      const int c = map[y * res + x];
      if (c < 0) continue;
      for (int dy = -cap; dy <= cap; ++dy) {
        for (int dx = -cap; dx <= cap; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= res || ny >= res) continue;
          const int d = map[ny * res + nx];
          if (d >= 0 && d != c) best = std::min(best, std::max(std::abs(dx), std::abs(dy)) - 1);
        }
      }
    }
  }
  return best;
}

void expect_valid_pack(const seams::TriMesh& mesh, const Eigen::MatrixXd& UV_in,
                       const texture::PackResult& pack, const texture::PackOptions& opt) {
  ASSERT_EQ(pack.UV.rows(), mesh.num_vertices());
  ASSERT_FALSE(pack.cancelled);
  const double margin = ((opt.padding + 1) / 2) / double(opt.resolution);
  std::vector<bool> used(mesh.num_vertices(), false);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) used[mesh.F(f, k)] = true;
  }
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!used[v]) continue;
    EXPECT_GE(pack.UV(v, 0), margin - 1e-12) << v;
    EXPECT_GE(pack.UV(v, 1), margin - 1e-12) << v;
    EXPECT_LE(pack.UV(v, 0), 1.0 - margin + 1e-12) << v;
    EXPECT_LE(pack.UV(v, 1), 1.0 - margin + 1e-12) << v;
  }
  // No mirroring: each face keeps its orientation, with the glTF sign flip (ccw in math
  // convention -> negative raw signed area in glTF convention).
  int flipped = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto a = [&](const Eigen::MatrixXd& M) {
      return seams::signed_area_2d(M.row(mesh.F(f, 0)).transpose(), M.row(mesh.F(f, 1)).transpose(),
                                   M.row(mesh.F(f, 2)).transpose());
    };
    const double before = a(UV_in), after = a(pack.UV);
    if (before != 0.0 && !(before * after < 0.0)) ++flipped;
  }
  EXPECT_EQ(flipped, 0);
  // One texel density: every edge's atlas length (texels) / 3D length == texel_density.
  double worst = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      const double l3 = (mesh.V.row(a) - mesh.V.row(b)).norm();
      const double luv = (pack.UV.row(a) - pack.UV.row(b)).norm() * opt.resolution;
      worst = std::max(worst, std::abs(luv / l3 / pack.texel_density - 1.0));
    }
  }
  EXPECT_LT(worst, 1e-9);
  long long overlapping = 0;
  const Eigen::VectorXi map = chart_map(mesh, pack, opt.resolution, &overlapping);
  EXPECT_EQ(overlapping, 0);
  EXPECT_GE(min_chart_gap(map, opt.resolution, opt.padding), opt.padding);
  // Utilization two ways: the reported UV area and the covered texel fraction.
  double covered = 0.0;
  for (Eigen::Index i = 0; i < map.size(); ++i) covered += map[i] >= 0;
  covered /= double(map.size());
  EXPECT_NEAR(covered, pack.utilization, 0.03);
}

// Utilization measured when written (Release): 40 charts at 1024 / padding 4: 0.711;
// 120 charts at 512 / padding 3: 0.649 (many small charts: the padding ring costs ~25% of
// their area); 30 Voronoi pieces with jagged boundaries at 1024 / padding 4: 0.663.
TEST(PackCharts, RandomChartsFitWithoutOverlapAndWithPadding) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  random_charts(40, 7, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 1024;
  opt.padding = 4;
  const texture::PackResult pack = texture::pack_charts(mesh, UV, opt);
  EXPECT_EQ(pack.charts, 40);
  expect_valid_pack(mesh, UV, pack, opt);
  EXPECT_GE(pack.utilization, 0.7);
  std::printf("40 random charts, 1024, padding 4: utilization %.3f, %d packings\n",
              pack.utilization, pack.scale_iterations);
}

TEST(PackCharts, ManySmallChartsFitWithoutOverlapAndWithPadding) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  random_charts(120, 7, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 512;
  opt.padding = 3;
  const texture::PackResult pack = texture::pack_charts(mesh, UV, opt);
  EXPECT_EQ(pack.charts, 120);
  expect_valid_pack(mesh, UV, pack, opt);
  EXPECT_GE(pack.utilization, 0.62);
  std::printf("120 random charts, 512, padding 3: utilization %.3f\n", pack.utilization);
}

TEST(PackCharts, VoronoiPiecesOfACutGrid) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  voronoi_pieces(30, 3, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 1024;
  opt.padding = 4;
  const texture::PackResult pack = texture::pack_charts(mesh, UV, opt);
  EXPECT_EQ(pack.charts, 30);
  expect_valid_pack(mesh, UV, pack, opt);
  EXPECT_GE(pack.utilization, 0.63);
  std::printf("30 Voronoi pieces, 1024, padding 4: utilization %.3f\n", pack.utilization);
}

TEST(PackCharts, DeterministicByteForByte) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  random_charts(60, 11, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 256;
  const texture::PackResult a = texture::pack_charts(mesh, UV, opt);
  const texture::PackResult b = texture::pack_charts(mesh, UV, opt);
  ASSERT_EQ(a.UV.size(), b.UV.size());
  EXPECT_EQ(std::memcmp(a.UV.data(), b.UV.data(), sizeof(double) * a.UV.size()), 0);
  EXPECT_EQ(a.utilization, b.utilization);
  EXPECT_EQ(a.texel_density, b.texel_density);
}

TEST(PackCharts, MathToGltfFlipGivesNegativeAreaForCcwFaces) {
  // One triangle, ccw in math convention; no rotation: the packed chart is the input
  // translated and scaled, with v flipped (v_gltf = c - s * v_math).
  seams::TriMesh mesh;
  mesh.V.resize(3, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  Eigen::MatrixXd UV = mesh.V.leftCols(2);
  texture::PackOptions opt;
  opt.resolution = 64;
  opt.padding = 2;
  opt.allow_rotation = false;
  const texture::PackResult pack = texture::pack_charts(mesh, UV, opt);
  const double s = pack.texel_density / opt.resolution;
  EXPECT_LT(seams::signed_area_2d(pack.UV.row(0).transpose(), pack.UV.row(1).transpose(),
                                  pack.UV.row(2).transpose()),
            0.0);
  // u grows with u_math, v_gltf falls as v_math grows: vertex 2 (v_math = 1) is above vertex 0.
  EXPECT_NEAR(pack.UV(1, 0) - pack.UV(0, 0), s, 1e-12);
  EXPECT_NEAR(pack.UV(1, 1) - pack.UV(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(pack.UV(2, 1) - pack.UV(0, 1), -s, 1e-12);
  // A mirrored input face (cw in math convention) stays mirrored: positive area.
  Eigen::MatrixXd mirrored = UV;
  mirrored.col(0) *= -1.0;
  const texture::PackResult m = texture::pack_charts(mesh, mirrored, opt);
  EXPECT_GT(seams::signed_area_2d(m.UV.row(0).transpose(), m.UV.row(1).transpose(),
                                  m.UV.row(2).transpose()),
            0.0);
}

TEST(PackCharts, RotationAlignsADiagonalSquare) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  std::mt19937 rng(5);
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  append_grid_chart(mesh, UV, 8, 8, 0.125, seams::kPi / 4, 1.0, rng, [](int, int) { return false; });
  texture::PackOptions opt;
  opt.resolution = 256;
  opt.padding = 2;
  const texture::PackResult rotated = texture::pack_charts(mesh, UV, opt);
  opt.allow_rotation = false;
  const texture::PackResult fixed = texture::pack_charts(mesh, UV, opt);
  // Aligned: the square fills the atlas up to the padding; at 45 degrees only half of it.
  EXPECT_GT(rotated.utilization, 0.95);
  EXPECT_LT(fixed.utilization, 0.52);
  EXPECT_GT(fixed.utilization, 0.45);
}

TEST(PackCharts, CubeFacesAsSixCharts) {
  // The six sides of the cube as charts (a cut mesh), UV = isometric planar projections.
  const seams::TriMesh cube = seams::make_cube(4);
  seams::TriMesh cut;
  cut.V.resize(3 * cube.num_faces(), 3);
  cut.F.resize(cube.num_faces(), 3);
  Eigen::MatrixXd UV(3 * cube.num_faces(), 2);
  // Split by face normal direction; per side duplicate the vertices (indices 3f+k, welded per
  // side below by sharing the same vertex id for the same position).
  std::vector<int> id(cube.num_vertices() * 6, -1);
  int nv = 0;
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Eigen::Vector3d p0 = cube.V.row(cube.F(f, 0)), p1 = cube.V.row(cube.F(f, 1)),
                          p2 = cube.V.row(cube.F(f, 2));
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const int side = 2 * axis + (n[axis] > 0);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int k = 0; k < 3; ++k) {
      const int v = cube.F(f, k);
      int& slot = id[v * 6 + side];
      if (slot < 0) {
        slot = nv++;
        cut.V.row(slot) = cube.V.row(v);
        // Orientation-preserving projection: (a, b, axis) is right-handed.
        const double sgn = n[axis] > 0 ? 1.0 : -1.0;
        UV.row(slot) << cube.V(v, a), sgn * cube.V(v, b);
      }
      cut.F(f, k) = slot;
    }
  }
  cut.V.conservativeResize(nv, 3);
  UV.conservativeResize(nv, 2);
  texture::PackOptions opt;
  opt.resolution = 256;
  opt.padding = 2;
  const texture::PackResult pack = texture::pack_charts(cut, UV, opt);
  EXPECT_EQ(pack.charts, 6);
  expect_valid_pack(cut, UV, pack, opt);
  EXPECT_GT(pack.utilization, 0.6);  // six squares in a square: 2 x 3 in the best case 0.67
}

TEST(PackCharts, BadInputThrows) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  random_charts(2, 1, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 4;
  EXPECT_THROW(texture::pack_charts(mesh, UV, opt), seams::InvalidInput);
  opt = {};
  opt.padding = -1;
  EXPECT_THROW(texture::pack_charts(mesh, UV, opt), seams::InvalidInput);
  EXPECT_THROW(texture::pack_charts(mesh, UV.leftCols(1), {}), seams::InvalidInput);
  Eigen::MatrixXd bad = UV;
  bad(mesh.F(0, 0), 0) = std::nan("");
  EXPECT_THROW(texture::pack_charts(mesh, bad, {}), seams::InvalidInput);
}

TEST(PackCharts, ProgressCanCancel) {
  seams::TriMesh mesh;
  Eigen::MatrixXd UV;
  random_charts(5, 2, mesh, UV);
  texture::PackOptions opt;
  opt.resolution = 128;
  int calls = 0;
  opt.progress = [&](double f) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    return ++calls < 2;
  };
  const texture::PackResult pack = texture::pack_charts(mesh, UV, opt);
  EXPECT_TRUE(pack.cancelled);
  EXPECT_EQ(pack.UV.rows(), 0);
  EXPECT_EQ(calls, 2);
}

}  // namespace
