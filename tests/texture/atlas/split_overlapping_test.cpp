#include "texture/atlas/split_overlapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/disjoint_sets.h"
#include "tests/texture/atlas/chart_fixtures.h"
#include "texture/bake/rasterize.h"

namespace {

using texture_test::all_faces;

// Texels covered twice when the faces are rasterized alone, UV mapped from box lo..hi.
long long overlapping_texels(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces) {
  Eigen::MatrixXi F(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) F.row(i) = mesh.F.row(faces[i]);
  const Eigen::Vector2d lo = UV.colwise().minCoeff(), hi = UV.colwise().maxCoeff();
  Eigen::MatrixXd T(UV.rows(), 2);
  for (int v = 0; v < UV.rows(); ++v) T.row(v) = (UV.row(v) - lo.transpose()).cwiseQuotient((hi - lo).transpose());
  bake::RasterOptions ro;
  ro.width = ro.height = 512;
  return bake::rasterize(F, T, ro).overlapping_texels;
}

// Faces of one piece are connected through shared vertices.
bool vertex_connected(const mesh::TriMesh& mesh, const std::vector<int>& piece) {
  mesh::DisjointSets sets(mesh.num_vertices());
  for (int f : piece)
    for (int k = 1; k < 3; ++k) sets.unite(mesh.F(f, k), mesh.F(f, 0));
  for (int f : piece)
    if (sets.find(mesh.F(f, 0)) != sets.find(mesh.F(piece[0], 0))) return false;
  return true;
}

TEST(SplitOverlapping, SpiralStripSplitsIntoTwoNonOverlappingPieces) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  texture_test::spiral_strip(120, 1.5, mesh, UV);  // 1.5 turns: the last half turn lies on the first
  ASSERT_GT(overlapping_texels(mesh, UV, all_faces(mesh)), 1000);
  const atlas::OverlapSplitResult r = atlas::split_overlapping(mesh.F, UV, all_faces(mesh));
  ASSERT_EQ(r.pieces.size(), 2u);
  std::vector<int> seen;
  for (const std::vector<int>& piece : r.pieces) {
    EXPECT_TRUE(std::is_sorted(piece.begin(), piece.end()));
    EXPECT_TRUE(vertex_connected(mesh, piece));
    EXPECT_EQ(overlapping_texels(mesh, UV, piece), 0);
    seen.insert(seen.end(), piece.begin(), piece.end());
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, all_faces(mesh));
  // Grown from face 0 along the strip, the first piece is one full turn (of 1.5): 2/3 of the faces.
  EXPECT_NEAR(static_cast<double>(r.pieces[0].size()) / mesh.num_faces(), 2.0 / 3.0, 0.02);
}

TEST(SplitOverlapping, ChartsThatDoNotOverlapStayWhole) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  texture_test::spiral_strip(60, 0.9, mesh, UV);  // less than a turn: no overlap
  EXPECT_EQ(atlas::split_overlapping(mesh.F, UV, all_faces(mesh)).pieces.size(), 1u);
  // Random single charts (rectangles, L shapes, frames with holes, staircases): one piece each.
  for (unsigned seed = 1; seed <= 12; ++seed) {
    texture_test::random_charts(1, seed, mesh, UV);
    const atlas::OverlapSplitResult r = atlas::split_overlapping(mesh.F, UV, all_faces(mesh));
    ASSERT_EQ(r.pieces.size(), 1u) << seed;
    EXPECT_EQ(r.pieces[0], all_faces(mesh)) << seed;
  }
}

TEST(SplitOverlapping, FlippedTriangleBecomesItsOwnPiece) {
  // A 2 x 1 quad strip, vertex 4 pulled across so that one triangle folds over its neighbour.
  mesh::TriMesh mesh;
  mesh.V.resize(6, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0;
  mesh.F.resize(4, 3);
  mesh.F << 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4;
  Eigen::MatrixXd UV = mesh.V.leftCols(2);
  EXPECT_EQ(atlas::split_overlapping(mesh.F, UV, all_faces(mesh)).pieces.size(), 1u);
  UV.row(4) << 2.5, 0.5;  // faces 0, 1 now cover faces 2, 3
  const atlas::OverlapSplitResult r = atlas::split_overlapping(mesh.F, UV, all_faces(mesh));
  ASSERT_GE(r.pieces.size(), 2u);
  for (const std::vector<int>& piece : r.pieces) EXPECT_EQ(overlapping_texels(mesh, UV, piece), 0);
}

TEST(SplitOverlapping, BadInputThrows) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  texture_test::spiral_strip(10, 0.5, mesh, UV);
  EXPECT_THROW(atlas::split_overlapping(mesh.F, UV, {mesh.num_faces()}), mesh::InvalidInput);
  EXPECT_THROW(atlas::split_overlapping(mesh.F, UV.topRows(3), {0, 1, 2}), mesh::InvalidInput);
}

}  // namespace

// A fan of n faces around one vertex spanning `turns` of a full turn in UV.
void fan(int n, double turns, mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  UV.resize(n + 2, 2);
  UV.row(0) << 0.0, 0.0;
  for (int i = 0; i <= n; ++i) {
    const double t = 2 * M_PI * turns * i / n;
    UV.row(i + 1) << std::cos(t), std::sin(t);
  }
  mesh.V = Eigen::MatrixXd::Zero(n + 2, 3);
  mesh.V.leftCols(2) = UV;
  mesh.F.resize(n, 3);
  for (int i = 0; i < n; ++i) mesh.F.row(i) << 0, i + 1, i + 2;
}

TEST(SplitOverlapping, FanOfManyFacesAroundOneVertex) {
  // Every face of a fan touches the centre's grid cell: the former grid test was quadratic
  // (10,000 faces: no answer in 60 s). 300,000 faces, one piece; 1.5 turns, two pieces.
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  fan(300000, 0.999, mesh, UV);
  EXPECT_EQ(atlas::split_overlapping(mesh.F, UV, all_faces(mesh)).pieces.size(), 1u);
  fan(300000, 1.5, mesh, UV);
  const atlas::OverlapSplitResult r = atlas::split_overlapping(mesh.F, UV, all_faces(mesh));
  ASSERT_EQ(r.pieces.size(), 2u);
  EXPECT_EQ(r.pieces[0].size(), 200000u);  // the first full turn, grown from face 0
  EXPECT_EQ(r.pieces[1].size(), 100000u);
}
