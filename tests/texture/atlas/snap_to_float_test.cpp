#include "texture/atlas/snap_to_float.h"

#include <gtest/gtest.h>

#include <cmath>

#include "seams/mesh/shapes.h"

namespace {

double area(const Eigen::MatrixXd& UV, int a, int b, int c) {
  return 0.5 * ((UV(b, 0) - UV(a, 0)) * (UV(c, 1) - UV(a, 1)) - (UV(c, 0) - UV(a, 0)) * (UV(b, 1) - UV(a, 1)));
}

bool all_floats(const Eigen::MatrixXd& UV) {
  for (int i = 0; i < UV.rows(); ++i)
    for (int c = 0; c < 2; ++c)
      if (UV(i, c) != static_cast<double>(static_cast<float>(UV(i, c)))) return false;
  return true;
}

// Vertex 1 lies 1e-9 off the diagonal p0 p2, far below a float step (6e-8 at 0.5): rounding
// puts it on the line and collapses face 0; a second face on vertex 1, on the other side,
// must keep its orientation through the repair.
TEST(SnapUvToFloat, RepairsASliverThatRoundingCollapses) {
  Eigen::MatrixXd UV(4, 2);
  UV << 0.25, 0.25, 0.5 + 1e-9, 0.5, 0.75, 0.75, 0.75, 0.25;
  Eigen::MatrixXi F(2, 3);
  F << 0, 2, 1,   // signed area -2.5e-10: the orientation (sign -1) every face has
       0, 1, 3;
  ASSERT_LT(area(UV, 0, 2, 1), 0.0);
  ASSERT_LT(area(UV, 0, 1, 3), 0.0);
  Eigen::MatrixXd rounded = UV.cast<float>().cast<double>();
  ASSERT_EQ(area(rounded, 0, 2, 1), 0.0);  // the failure the repair is for

  const atlas::SnapResult r = atlas::snap_uv_to_float(F, UV, -1);
  EXPECT_EQ(r.repaired, 1);
  EXPECT_EQ(r.unrepaired, 0);
  EXPECT_TRUE(all_floats(UV));
  EXPECT_LT(area(UV, 0, 2, 1), 0.0);
  EXPECT_LT(area(UV, 0, 1, 3), 0.0);
  EXPECT_LE((UV - rounded).cwiseAbs().maxCoeff(), 4 * 6e-8);  // a few float steps at most
}

TEST(SnapUvToFloat, OrdinaryLayoutIsOnlyRounded) {
  const mesh::TriMesh grid = mesh::make_grid(20, 20, 0.0, 1);
  Eigen::MatrixXd UV = grid.V.leftCols(2) / 3.0;  // values that are not floats
  const Eigen::MatrixXd rounded = UV.cast<float>().cast<double>();
  int positive = 0;
  for (int f = 0; f < grid.num_faces(); ++f) positive += area(UV, grid.F(f, 0), grid.F(f, 1), grid.F(f, 2)) > 0;
  ASSERT_EQ(positive, grid.num_faces());
  const atlas::SnapResult r = atlas::snap_uv_to_float(grid.F, UV, +1);
  EXPECT_EQ(r.repaired, 0);
  EXPECT_EQ(r.unrepaired, 0);
  EXPECT_EQ((UV - rounded).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
