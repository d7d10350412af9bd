#include "texture/atlas/chart_sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "seams/mesh/errors.h"
#include "tests/texture/atlas/chart_fixtures.h"

namespace {

// A U: a 6 x 6 grid of cells (h = 0.5) without the cells of the inner columns 2..3 above
// row 1, so a horizontal line high up meets two arms.
void u_shape(mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  std::mt19937 rng(3);
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  texture_test::append_grid_chart(mesh, UV, 6, 6, 0.5, 0.0, 1.0, rng,
                                  [](int i, int j) { return i >= 2 && i < 4 && j >= 2; });
}

using texture_test::all_faces;

TEST(ChartSweep, CutLengthsMatchTheEdgesBetweenTheSides) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  u_shape(mesh, UV);
  const atlas::SweepChart chart = atlas::sweep_chart(mesh, UV, all_faces(mesh), "test");
  ASSERT_EQ(chart.faces.size(), 56u);  // 36 - 8 cells, two faces each
  EXPECT_NEAR(chart.total_area, 28 * 0.25, 1e-9);
  const atlas::Sweep sweep = atlas::sweep_along(chart, Eigen::Vector2d(std::cos(0.3), std::sin(0.3)));
  ASSERT_EQ(sweep.cut.size(), 55u);
  for (int p = 0; p < 55; ++p) {
    double expected = 0.0;
    for (const auto& e : chart.interior)
      if ((sweep.rank[e.a] <= p) != (sweep.rank[e.b] <= p)) expected += e.length;
    EXPECT_NEAR(sweep.cut[p], expected, 1e-12) << "position " << p;
  }
}

TEST(ChartSweep, SidePiecesAreEdgeConnectedComponents) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  u_shape(mesh, UV);
  const atlas::SweepChart chart = atlas::sweep_chart(mesh, UV, all_faces(mesh), "test");
  // Above the line v = 1.25 (UV in cell units of h), the two arms; below, the base.
  std::vector<int> side(chart.faces.size());
  for (size_t i = 0; i < side.size(); ++i) side[i] = chart.centroid[i].y() > 1.0 ? 1 : 0;
  const std::vector<std::vector<int>> pieces = atlas::side_pieces(chart, side);
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_EQ(pieces[0].size(), 24u);  // base: 2 rows of 6 cells
  EXPECT_EQ(pieces[1].size() + pieces[2].size(), 32u);
  EXPECT_EQ(pieces[1].size(), pieces[2].size());
  for (const auto& piece : pieces) EXPECT_TRUE(std::is_sorted(piece.begin(), piece.end()));
}

// A strip of 8 x 2 cells (h = 0.5) whose column 4 keeps only its lower cell: with the first
// column's faces held on side 0 and the last column's on side 1, the minimum cut is one edge
// beside that neck cell (0.5; its diagonal costs 0.71, a cut across the strip 1.0).
TEST(ChartSweep, MinimumCutCrossesTheNeck) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  std::mt19937 rng(5);
  texture_test::append_grid_chart(mesh, UV, 8, 2, 0.5, 0.0, 1.0, rng, [](int i, int j) { return i == 4 && j == 1; });
  const atlas::SweepChart chart = atlas::sweep_chart(mesh, UV, all_faces(mesh), "test");
  ASSERT_EQ(chart.faces.size(), 30u);
  std::vector<int> layer(chart.faces.size(), -1);
  for (size_t i = 0; i < layer.size(); ++i) {
    if (chart.centroid[i].x() < 0.5) layer[i] = 0;
    if (chart.centroid[i].x() > 3.5) layer[i] = 1;
  }
  const std::vector<int> side = atlas::minimum_cut(chart, layer);
  int on_side0 = 0;
  for (size_t i = 0; i < side.size(); ++i) {
    if (layer[i] >= 0) EXPECT_EQ(side[i], layer[i]) << "face " << i;
    on_side0 += side[i] == 0;
  }
  EXPECT_NEAR(atlas::cut_length(chart, side), 0.5, 1e-9);
  EXPECT_TRUE(on_side0 == 16 || on_side0 == 18) << on_side0;  // the neck cell on either side
  EXPECT_EQ(atlas::side_pieces(chart, side).size(), 2u);
}

TEST(ChartSweep, RejectsFacesOutOfRange) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  u_shape(mesh, UV);
  EXPECT_THROW(atlas::sweep_chart(mesh, UV, {0, mesh.num_faces()}, "test"), mesh::InvalidInput);
}

}  // namespace
