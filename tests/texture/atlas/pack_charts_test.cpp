#include "texture/atlas/pack_charts.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/mesh.h"
#include "tests/support/cut_cube.h"
#include "tests/texture/atlas/chart_fixtures.h"
#include "texture/bake/rasterize.h"

namespace {

using texture_test::append_grid_chart;
using texture_test::random_charts;

// Generated charts: a mesh and its input UVs.
struct Charts {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
};

Charts make_random_charts(int count, unsigned seed) {
  Charts c;
  random_charts(count, seed, c.mesh, c.UV);
  return c;
}

// The charts of a cut grid: a 40 x 40 grid split into Voronoi pieces around random seeds,
// every piece with its own copy of its vertices (a cut mesh); UV = planar (x, y).
void voronoi_pieces(int pieces, unsigned seed, mesh::TriMesh& cut, Eigen::MatrixXd& UV) {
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
Eigen::VectorXi chart_map(const atlas::PackResult& pack, int res,
                          long long* overlapping) {
  bake::RasterOptions ro;
  ro.width = ro.height = res;
  const bake::RasterResult r = bake::rasterize(pack.F, pack.UV, ro);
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

// The packed mesh: input vertices copied where splitting duplicated them (pack.F,
// pack.to_input_vertex); the input UV carried along.
void packed_mesh(const mesh::TriMesh& in, const Eigen::MatrixXd& UV_in, const atlas::PackResult& pack,
                 mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  const int n = static_cast<int>(pack.to_input_vertex.size());
  mesh.V.resize(n, 3);
  UV.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    mesh.V.row(i) = in.V.row(pack.to_input_vertex(i));
    UV.row(i) = UV_in.row(pack.to_input_vertex(i));
  }
  mesh.F = pack.F;
}

// isometric: the input UV has the 3D edge lengths up to a per-chart scale (then one texel
// density is checked edge by edge).
void expect_valid_pack(const mesh::TriMesh& input, const Eigen::MatrixXd& input_UV,
                       const atlas::PackResult& pack, const atlas::PackOptions& opt, bool isometric = true) {
  ASSERT_FALSE(pack.cancelled);
  ASSERT_EQ(pack.UV.rows(), pack.to_input_vertex.size());
  ASSERT_GE(pack.UV.rows(), input.num_vertices());
  ASSERT_EQ(pack.F.rows(), input.num_faces());
  for (int v = 0; v < input.num_vertices(); ++v) ASSERT_EQ(pack.to_input_vertex(v), v);
  // Every face keeps its corners' input vertices.
  for (int f = 0; f < input.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(pack.to_input_vertex(pack.F(f, k)), input.F(f, k));
  }
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV_in;
  packed_mesh(input, input_UV, pack, mesh, UV_in);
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
      return mesh::signed_area_2d(M.row(mesh.F(f, 0)).transpose(), M.row(mesh.F(f, 1)).transpose(),
                                   M.row(mesh.F(f, 2)).transpose());
    };
    const double before = a(UV_in), after = a(pack.UV);
    if (before != 0.0 && !(before * after < 0.0)) ++flipped;
  }
  EXPECT_EQ(flipped, 0);
  // One texel density: every edge's atlas length (texels) == 3D length * texel_density, up to
  // the rounding of the UVs to glTF's floats (under 3e-8 per coordinate, 1e-7 per edge).
  double worst = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      const double l3 = (mesh.V.row(a) - mesh.V.row(b)).norm();
      const double luv = (pack.UV.row(a) - pack.UV.row(b)).norm() * opt.resolution;
      worst = std::max(worst, std::abs(luv - l3 * pack.texel_density) / opt.resolution);
    }
  }
  if (isometric) {
    EXPECT_LT(worst, 1e-7);
  }
  long long overlapping = 0;
  const Eigen::VectorXi map = chart_map(pack, opt.resolution, &overlapping);
  EXPECT_EQ(overlapping, 0);
  EXPECT_GE(min_chart_gap(map, opt.resolution, opt.padding), opt.padding);
  // Utilization two ways: the reported UV area and the covered texel fraction.
  double covered = 0.0;
  for (Eigen::Index i = 0; i < map.size(); ++i) covered += map[i] >= 0;
  covered /= double(map.size());
  EXPECT_NEAR(covered, pack.utilization, 0.03);
}

namespace {

// Packs `charts` generated charts at `resolution` with `padding`, checks the packing
// (expect_valid_pack; every input chart packed, with its neck and overlap pieces) and its
// utilization (at least `min_utilization`), and prints the utilization.
void expect_good_pack(const char* what, const Charts& c, int charts, int resolution, int padding,
                      double min_utilization) {
  const mesh::TriMesh& mesh = c.mesh;
  const Eigen::MatrixXd& UV = c.UV;
  atlas::PackOptions opt;
  opt.resolution = resolution;
  opt.padding = padding;
  const atlas::PackResult pack = atlas::pack_charts(mesh, UV, opt);
  EXPECT_EQ(pack.charts, charts + pack.neck_pieces + pack.overlap_pieces);
  expect_valid_pack(mesh, UV, pack, opt);
  EXPECT_GE(pack.utilization, min_utilization);
  std::printf("%s, %d, padding %d: utilization %.3f, %d packings\n", what, resolution, padding, pack.utilization,
              pack.scale_iterations);
}

}  // namespace

// Utilization measured when written (Release): 40 charts at 1024 / padding 4: 0.711;
// 120 charts at 512 / padding 3: 0.649 (many small charts: the padding ring costs ~25% of
// their area); 30 Voronoi pieces with jagged boundaries at 1024 / padding 4: 0.663. With 16
// orientations, the lowest-top placement score and the coarse-to-fine scale search (which
// find other local optima: feasibility is not monotone in the scale): 0.688, 0.636, 0.669.
TEST(PackCharts, RandomChartsFitWithoutOverlapAndWithPadding) {
  expect_good_pack("40 random charts", make_random_charts(40, 7), 40, 1024, 4, 0.68);
}

TEST(PackCharts, ManySmallChartsFitWithoutOverlapAndWithPadding) {
  expect_good_pack("120 random charts", make_random_charts(120, 7), 120, 512, 3, 0.62);
}

TEST(PackCharts, VoronoiPiecesOfACutGrid) {
  Charts pieces;
  voronoi_pieces(30, 3, pieces.mesh, pieces.UV);
  expect_good_pack("30 Voronoi pieces", pieces, 30, 1024, 4, 0.63);
}

TEST(PackCharts, DeterministicByteForByte) {
  auto [mesh, UV] = make_random_charts(60, 11);
  atlas::PackOptions opt;
  opt.resolution = 256;
  const atlas::PackResult a = atlas::pack_charts(mesh, UV, opt);
  const atlas::PackResult b = atlas::pack_charts(mesh, UV, opt);
  ASSERT_EQ(a.UV.size(), b.UV.size());
  EXPECT_EQ(std::memcmp(a.UV.data(), b.UV.data(), sizeof(double) * a.UV.size()), 0);
  EXPECT_EQ(a.utilization, b.utilization);
  EXPECT_EQ(a.texel_density, b.texel_density);
}

TEST(PackCharts, MathToGltfFlipGivesNegativeAreaForCcwFaces) {
  // One triangle, ccw in math convention; no rotation: the packed chart is the input
  // translated and scaled, with v flipped (v_gltf = c - s * v_math).
  const mesh::TriMesh mesh = texture_test::one_triangle();
  Eigen::MatrixXd UV = mesh.V.leftCols(2);
  atlas::PackOptions opt;
  opt.resolution = 64;
  opt.padding = 2;
  opt.allow_rotation = false;
  opt.max_splits = 0;
  const atlas::PackResult pack = atlas::pack_charts(mesh, UV, opt);
  const double s = pack.texel_density / opt.resolution;
  EXPECT_LT(mesh::signed_area_2d(pack.UV.row(0).transpose(), pack.UV.row(1).transpose(),
                                  pack.UV.row(2).transpose()),
            0.0);
  // u grows with u_math, v_gltf falls as v_math grows: vertex 2 (v_math = 1) is above vertex 0
  // (to float precision: the UVs are glTF's floats).
  EXPECT_NEAR(pack.UV(1, 0) - pack.UV(0, 0), s, 1e-7);
  EXPECT_NEAR(pack.UV(1, 1) - pack.UV(0, 1), 0.0, 1e-7);
  EXPECT_NEAR(pack.UV(2, 1) - pack.UV(0, 1), -s, 1e-7);
  // A mirrored input face (cw in math convention) stays mirrored: positive area.
  Eigen::MatrixXd mirrored = UV;
  mirrored.col(0) *= -1.0;
  const atlas::PackResult m = atlas::pack_charts(mesh, mirrored, opt);
  EXPECT_GT(mesh::signed_area_2d(m.UV.row(0).transpose(), m.UV.row(1).transpose(),
                                  m.UV.row(2).transpose()),
            0.0);
}

TEST(PackCharts, RotationAlignsADiagonalSquare) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  std::mt19937 rng(5);
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  append_grid_chart(mesh, UV, 8, 8, 0.125, mesh::kPi / 4, 1.0, rng, [](int, int) { return false; });
  atlas::PackOptions opt;
  opt.resolution = 256;
  opt.padding = 2;
  opt.max_splits = 0;  // one chart: rotation alone
  const atlas::PackResult rotated = atlas::pack_charts(mesh, UV, opt);
  opt.allow_rotation = false;
  const atlas::PackResult fixed = atlas::pack_charts(mesh, UV, opt);
  // Aligned: the square fills the atlas up to the padding; at 45 degrees only half of it.
  EXPECT_GT(rotated.utilization, 0.95);
  EXPECT_LT(fixed.utilization, 0.52);
  EXPECT_GT(fixed.utilization, 0.45);
}

TEST(PackCharts, CubeFacesAsSixCharts) {
  // The six sides of the cube as charts (a cut mesh), UV = isometric planar projections.
  mesh::TriMesh cut;
  Eigen::MatrixXd UV;
  test_support::cut_cube(4, cut, UV);
  atlas::PackOptions opt;
  opt.resolution = 256;
  opt.padding = 2;
  const atlas::PackResult pack = atlas::pack_charts(cut, UV, opt);
  EXPECT_EQ(pack.charts, 6);
  expect_valid_pack(cut, UV, pack, opt);
  EXPECT_GT(pack.utilization, 0.6);  // six squares in a square: 2 x 3 in the best case 0.67
}

TEST(PackCharts, BadInputThrows) {
  auto [mesh, UV] = make_random_charts(2, 1);
  atlas::PackOptions opt;
  opt.resolution = 4;
  EXPECT_THROW(atlas::pack_charts(mesh, UV, opt), mesh::InvalidInput);
  opt = {};
  opt.padding = -1;
  EXPECT_THROW(atlas::pack_charts(mesh, UV, opt), mesh::InvalidInput);
  EXPECT_THROW(atlas::pack_charts(mesh, UV.leftCols(1), {}), mesh::InvalidInput);
  opt = {};
  opt.neck_charts = 0;
  EXPECT_THROW(atlas::pack_charts(mesh, UV, opt), mesh::InvalidInput);
  opt = {};
  opt.neck_piece_fractions = {0.1, 0.6};
  EXPECT_THROW(atlas::pack_charts(mesh, UV, opt), mesh::InvalidInput);
  opt.neck_piece_fractions.clear();
  EXPECT_THROW(atlas::pack_charts(mesh, UV, opt), mesh::InvalidInput);
  Eigen::MatrixXd bad = UV;
  bad(mesh.F(0, 0), 0) = std::nan("");
  EXPECT_THROW(atlas::pack_charts(mesh, bad, {}), mesh::InvalidInput);
}

TEST(PackCharts, ProgressCanCancel) {
  auto [mesh, UV] = make_random_charts(5, 2);
  atlas::PackOptions opt;
  opt.resolution = 128;
  int calls = 0;
  opt.progress = [&](double f) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    return ++calls < 2;
  };
  const atlas::PackResult pack = atlas::pack_charts(mesh, UV, opt);
  EXPECT_TRUE(pack.cancelled);
  EXPECT_EQ(pack.UV.rows(), 0);
  EXPECT_EQ(calls, 2);
}

}  // namespace

namespace {

// A strip 48 x 3 cells (one chart far from square): alone it fills a square atlas by 1/16
// (lying flat) to 0.11 (on the diagonal).
void long_strip(mesh::TriMesh& mesh, Eigen::MatrixXd& UV, double h) {
  std::mt19937 rng(21);
  mesh = mesh::TriMesh();
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  append_grid_chart(mesh, UV, 48, 3, h, 0.2, 1.0, rng, [](int, int) { return false; });
}

atlas::PackOptions options_at(int resolution, int max_splits) {
  atlas::PackOptions opt;
  opt.resolution = resolution;
  opt.max_splits = max_splits;
  return opt;
}

TEST(PackCharts, NeckCutsRaiseUtilizationAndAreReported) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  const double h = 0.05;
  long_strip(mesh, UV, h);
  atlas::PackOptions opt = options_at(512, 0);
  const atlas::PackResult one = atlas::pack_charts(mesh, UV, opt);
  EXPECT_EQ(one.charts, 1);
  EXPECT_EQ(one.neck_pieces, 0);
  EXPECT_EQ(one.added_seam_length, 0.0);
  EXPECT_EQ(one.UV.rows(), mesh.num_vertices());
  EXPECT_LT(one.utilization, 0.12);  // 1/16 lying flat, 0.109 along the diagonal
  opt.max_splits = 12;
  const atlas::PackResult cut = atlas::pack_charts(mesh, UV, opt);
  expect_valid_pack(mesh, UV, cut, opt);
  EXPECT_GT(cut.charts, 1);
  EXPECT_EQ(cut.charts, 1 + cut.neck_pieces);
  EXPECT_GT(cut.utilization, 3 * one.utilization);
  // Every cut crosses the strip, 3 cells wide: at least 3 edges of length h each.
  EXPECT_GE(cut.added_seam_length, 3 * h * cut.neck_pieces - 1e-9);
  EXPECT_LE(cut.added_seam_length, 8 * h * cut.neck_pieces);
  // Vertex copies two ways: one per distinct (chart, input vertex) pair.
  std::vector<std::pair<int, int>> pairs;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) pairs.emplace_back(cut.face_chart[f], mesh.F(f, k));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<bool> used(mesh.num_vertices(), false);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) used[mesh.F(f, k)] = true;
  const int unused = static_cast<int>(std::count(used.begin(), used.end(), false));
  EXPECT_EQ(cut.UV.rows(), static_cast<Eigen::Index>(pairs.size()) + unused);
  std::printf("48 x 3 strip, 512: utilization %.3f alone, %.3f in %d pieces\n", one.utilization,
              cut.utilization, cut.charts);
}

// A 16 x 16 square with a tail 14 cells long and one cell wide: the tail (5% of the area)
// stretches the square box to 30 cells, so alone the chart fills at most 270 / 900.
TEST(PackCharts, NeckCutTakesOffAProtrudingLimbWithAShortCut) {
  std::mt19937 rng(5);
  mesh::TriMesh mesh;
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  Eigen::MatrixXd UV(0, 2);
  const double h = 0.05;
  append_grid_chart(mesh, UV, 30, 16, h, 0.3, 1.0, rng, [](int i, int j) { return i >= 16 && j != 7; });
  atlas::PackOptions opt = options_at(512, 12);
  const atlas::PackResult cut = atlas::pack_charts(mesh, UV, opt);
  expect_valid_pack(mesh, UV, cut, opt);
  EXPECT_GE(cut.utilization, opt.target_utilization);
  EXPECT_EQ(cut.neck_pieces, 1);
  // Across the tail: the one-cell-wide tail is cut off by at most its two edges.
  EXPECT_LE(cut.added_seam_length, 2 * h + 1e-9);
  // Pieces of at least a fifth of the area each can only be cut through the square.
  opt.neck_piece_fractions = {0.2};
  const atlas::PackResult halves = atlas::pack_charts(mesh, UV, opt);
  expect_valid_pack(mesh, UV, halves, opt);
  EXPECT_GE(halves.added_seam_length, 8 * h - 1e-9);
}

TEST(PackCharts, SelfOverlappingChartIsSplitBeforePacking) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  texture_test::spiral_strip(120, 1.5, mesh, UV);
  atlas::PackOptions opt = options_at(512, 0);
  const atlas::PackResult pack = atlas::pack_charts(mesh, UV, opt);
  EXPECT_EQ(pack.overlap_pieces, 1);
  EXPECT_EQ(pack.charts, 2);
  expect_valid_pack(mesh, UV, pack, opt, /*isometric=*/false);  // includes: no texel covered twice
  // Only the three vertices across the strip where the pieces meet are copied.
  EXPECT_EQ(pack.UV.rows(), mesh.num_vertices() + 3);
  opt.split_overlapping = false;
  const atlas::PackResult kept = atlas::pack_charts(mesh, UV, opt);
  EXPECT_EQ(kept.charts, 1);
  long long overlapping = 0;
  chart_map(kept, opt.resolution, &overlapping);
  EXPECT_GT(overlapping, 100);
}

// The faces of one page of a paged packing as a packing of their own (all vertices kept).
atlas::PackResult page_of(const atlas::PackResult& pack, int page) {
  atlas::PackResult out = pack;
  std::vector<int> faces;
  for (int f = 0; f < pack.F.rows(); ++f)
    if (pack.face_page[f] == page) faces.push_back(f);
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  out.face_chart.resize(static_cast<Eigen::Index>(faces.size()));
  for (size_t i = 0; i < faces.size(); ++i) {
    out.F.row(i) = pack.F.row(faces[i]);
    out.face_chart[i] = pack.face_chart[faces[i]];
  }
  return out;
}

// At a fixed texel density the charts fill as many pages as they need: the density is the one
// asked, every page is a valid packing of its own (no texel covered twice, the padding kept),
// every page has charts, and a chart longer than a page is cut at a neck until it fits.
TEST(PackCharts, PagesAtAFixedDensity) {
  const Charts c = make_random_charts(40, 7);
  double area = 0.0;
  for (int f = 0; f < c.mesh.num_faces(); ++f)
    area += mesh::triangle_area(c.mesh.V.row(c.mesh.F(f, 0)), c.mesh.V.row(c.mesh.F(f, 1)), c.mesh.V.row(c.mesh.F(f, 2)));
  atlas::PackOptions opt;
  opt.resolution = 256;
  opt.texel_density = std::sqrt(2.5 * 256.0 * 256.0 / area);  // the charts' area alone: 2.5 pages
  const atlas::PackResult pack = atlas::pack_charts(c.mesh, c.UV, opt);
  ASSERT_GE(pack.pages, 3);
  EXPECT_EQ(pack.texel_density, opt.texel_density);
  EXPECT_EQ(pack.charts, 40 + pack.neck_pieces + pack.overlap_pieces);
  EXPECT_NEAR(pack.utilization, 2.5 / pack.pages, 0.01);
  EXPECT_EQ(pack.face_page.size(), c.mesh.num_faces());
  for (int page = 0; page < pack.pages; ++page) {
    const atlas::PackResult one = page_of(pack, page);
    EXPECT_GT(one.F.rows(), 0) << page;
    long long overlapping = 0;
    const Eigen::VectorXi map = chart_map(one, opt.resolution, &overlapping);
    EXPECT_EQ(overlapping, 0) << page;
    EXPECT_GE(min_chart_gap(map, opt.resolution, opt.padding), opt.padding) << page;
    for (int f = 0; f < one.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(one.UV.row(one.F(f, k)).minCoeff(), 0.0);
        EXPECT_LE(one.UV.row(one.F(f, k)).maxCoeff(), 1.0);
      }
  }
  // The 48 x 3 strip (2.4 units long) at 100 texels per unit on 128^2 pages: cut until each
  // piece fits a page, at the density asked.
  mesh::TriMesh strip;
  Eigen::MatrixXd strip_uv;
  long_strip(strip, strip_uv, 0.05);
  opt.resolution = 128;
  opt.texel_density = 100.0;
  const atlas::PackResult cut = atlas::pack_charts(strip, strip_uv, opt);
  EXPECT_EQ(cut.texel_density, 100.0);
  EXPECT_GE(cut.neck_pieces, 1);
  EXPECT_EQ(cut.charts, 1 + cut.neck_pieces);
  EXPECT_GT(cut.added_seam_length, 0.0);
  for (int page = 0; page < cut.pages; ++page) {
    long long overlapping = 0;
    chart_map(page_of(cut, page), opt.resolution, &overlapping);
    EXPECT_EQ(overlapping, 0) << page;
  }
  // Deterministic.
  const atlas::PackResult again = atlas::pack_charts(strip, strip_uv, opt);
  EXPECT_EQ(again.UV, cut.UV);
  EXPECT_EQ(again.face_page, cut.face_page);
  // A face longer than a page: no cut can help, the density drops to what fits at once (its
  // longest edge, sqrt 2, across the page's 128 - 2 x 4 - 2 texels of room), no neck cut.
  const mesh::TriMesh tri = texture_test::one_triangle();
  const Eigen::MatrixXd tri_uv = tri.V.leftCols(2);
  opt.texel_density = 1000.0;
  const atlas::PackResult big = atlas::pack_charts(tri, tri_uv, opt);
  EXPECT_EQ(big.pages, 1);
  EXPECT_EQ(big.neck_pieces, 0);
  EXPECT_LE(big.texel_density, 118.0 / std::sqrt(2.0) + 1e-9);
  EXPECT_GE(big.texel_density, 0.95 * 118.0 / std::sqrt(2.0));
}

TEST(PackCharts, DeterministicWithSplits) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  long_strip(mesh, UV, 0.05);
  atlas::PackOptions opt;
  opt.resolution = 256;
  const atlas::PackResult a = atlas::pack_charts(mesh, UV, opt);
  const atlas::PackResult b = atlas::pack_charts(mesh, UV, opt);
  ASSERT_GT(a.charts, 1);
  ASSERT_EQ(a.UV.size(), b.UV.size());
  EXPECT_EQ(std::memcmp(a.UV.data(), b.UV.data(), sizeof(double) * a.UV.size()), 0);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.to_input_vertex, b.to_input_vertex);
}

}  // namespace
