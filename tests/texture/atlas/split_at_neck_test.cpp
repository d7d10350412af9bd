#include "texture/atlas/split_at_neck.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/mesh.h"
#include "tests/texture/atlas/chart_fixtures.h"

namespace {

using texture_test::all_faces;

double uv_area(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces) {
  double a = 0.0;
  for (int f : faces)
    a += std::abs(mesh::signed_area_2d(UV.row(mesh.F(f, 0)).transpose(), UV.row(mesh.F(f, 1)).transpose(),
                                        UV.row(mesh.F(f, 2)).transpose()));
  return a;
}

// A dumbbell: two 10 x 10 squares joined by a neck 2 cells wide and 6 long (cell size h), its
// UV rotated by 0.4 rad and scaled by 3 (the cut is measured in 3D).
void dumbbell(double h, mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  std::mt19937 rng(9);
  mesh = mesh::TriMesh();
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  texture_test::append_grid_chart(mesh, UV, 26, 10, h, 0.4, 3.0, rng,
                                  [](int i, int j) { return i >= 10 && i < 16 && (j < 4 || j >= 6); });
}

TEST(SplitAtNeck, DumbbellIsCutAcrossItsNeck) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  const double h = 0.1;
  dumbbell(h, mesh, UV);
  const atlas::NeckSplitResult r = atlas::split_at_neck(mesh, UV, all_faces(mesh));
  ASSERT_EQ(r.pieces.size(), 2u);
  // The narrowest cut crosses the neck along one grid line: two edges of length h.
  EXPECT_NEAR(r.cut_length, 2 * h, 1e-9);
  std::vector<int> seen;
  for (const std::vector<int>& piece : r.pieces) {
    EXPECT_TRUE(std::is_sorted(piece.begin(), piece.end()));
    // Each side holds one square and part of the neck: at least 100 of the 212 cells.
    EXPECT_GE(piece.size(), 200u);
    seen.insert(seen.end(), piece.begin(), piece.end());
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, all_faces(mesh));
  // Cut length two ways: 3D length of the edges whose two faces are on different pieces.
  std::vector<int> piece_of(mesh.num_faces());
  for (size_t p = 0; p < r.pieces.size(); ++p)
    for (int f : r.pieces[p]) piece_of[f] = static_cast<int>(p);
  double cut = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int g = f + 1; g < mesh.num_faces(); ++g) {
      if (piece_of[f] == piece_of[g]) continue;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          if (mesh.F(f, k) == mesh.F(g, (l + 1) % 3) && mesh.F(f, (k + 1) % 3) == mesh.F(g, l))
            cut += (mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3))).norm();
    }
  EXPECT_NEAR(cut, r.cut_length, 1e-9);
}

TEST(SplitAtNeck, EachSideKeepsTheMinimumArea) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  dumbbell(0.1, mesh, UV);
  for (double m : {0.1, 0.3, 0.45}) {
    atlas::NeckSplitOptions opt;
    opt.min_piece_area = m;
    const atlas::NeckSplitResult r = atlas::split_at_neck(mesh, UV, all_faces(mesh), opt);
    ASSERT_GE(r.pieces.size(), 2u) << m;
    const double total = uv_area(mesh, UV, all_faces(mesh));
    double smallest = total;
    for (const auto& piece : r.pieces) smallest = std::min(smallest, uv_area(mesh, UV, piece));
    // Sides keep >= m of the area; a side may fall apart into several pieces.
    double sum = 0.0;
    for (const auto& piece : r.pieces) sum += uv_area(mesh, UV, piece);
    EXPECT_NEAR(sum, total, 1e-9 * total);
    if (r.pieces.size() == 2) {
      EXPECT_GE(smallest, m * total * (1 - 1e-9)) << m;
    }
  }
}

TEST(SplitAtNeck, NothingToCutInOneTriangle) {
  const mesh::TriMesh mesh = texture_test::one_triangle();
  const atlas::NeckSplitResult r = atlas::split_at_neck(mesh, mesh.V.leftCols(2), {0});
  EXPECT_TRUE(r.pieces.empty());
  EXPECT_EQ(r.cut_length, 0.0);
}

TEST(SplitAtNeck, BadInputThrows) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  dumbbell(0.1, mesh, UV);
  atlas::NeckSplitOptions opt;
  opt.min_piece_area = 0.6;
  EXPECT_THROW(atlas::split_at_neck(mesh, UV, all_faces(mesh), opt), mesh::InvalidInput);
  opt.min_piece_area = 0.2;
  opt.directions = 0;
  EXPECT_THROW(atlas::split_at_neck(mesh, UV, all_faces(mesh), opt), mesh::InvalidInput);
  EXPECT_THROW(atlas::split_at_neck(mesh, UV, {mesh.num_faces()}), mesh::InvalidInput);
}

}  // namespace

namespace {

// A 24 x 24 grid chart without the cells off a diagonal band 6 cells wide: a strip at 45
// degrees, whose cut across runs at 45 degrees to the grid.
void diagonal_strip(mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  std::mt19937 rng(5);
  mesh = mesh::TriMesh();
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  texture_test::append_grid_chart(mesh, UV, 24, 24, 1.0, 0.0, 1.0, rng,
                                  [](int i, int j) { return std::abs(i - j) > 3; });
}

TEST(SplitAtNeck, BandCutIsNeverLongerThanTheLinesStaircase) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  diagonal_strip(mesh, UV);
  // One direction, the strip's own: the line crosses it at 45 degrees to the grid.
  atlas::NeckSplitOptions staircase;
  staircase.directions = 1;
  staircase.band = 0.0;
  atlas::NeckSplitOptions banded = staircase;
  banded.band = 0.1;
  const atlas::NeckSplitResult line = atlas::split_at_neck(mesh, UV, all_faces(mesh), staircase);
  const atlas::NeckSplitResult band = atlas::split_at_neck(mesh, UV, all_faces(mesh), banded);
  ASSERT_EQ(line.pieces.size(), 2u);
  ASSERT_EQ(band.pieces.size(), 2u);
  EXPECT_LE(band.cut_length, line.cut_length + 1e-12);
  // Across the strip at 45 degrees: a staircase of 6 unit edges.
  EXPECT_NEAR(band.cut_length, 6.0, 1e-9);
  atlas::NeckSplitOptions wide;
  wide.band = 0.6;
  EXPECT_THROW(atlas::split_at_neck(mesh, UV, all_faces(mesh), wide), mesh::InvalidInput);
}

}  // namespace
