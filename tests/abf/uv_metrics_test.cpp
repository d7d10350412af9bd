#include "abf/uv_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "seams/mesh/shapes.h"

namespace abf {
namespace {

// A flat grid's own xy coordinates are an isometric layout.
Eigen::MatrixXd planar_uv(const mesh::TriMesh& m) { return m.V.leftCols(2); }

TEST(UvMetrics, IsometryIsExactlyOneAtAnyScale) {
  const mesh::TriMesh grid = mesh::make_grid(6, 5);
  for (double scale : {1e-4, 1.0, 1e4}) {
    const UvMetrics m = uv_metrics(grid, scale * planar_uv(grid));
    EXPECT_NEAR(m.uv_scale, 1.0 / scale, 1e-9 / scale);
    EXPECT_NEAR(m.stretch_l2, 1.0, 1e-9);
    EXPECT_NEAR(m.symmetric_dirichlet_mean, 1.0, 1e-9);
    EXPECT_NEAR(m.area_distortion_max, 1.0, 1e-9);
    EXPECT_NEAR(m.conformal_max, 1.0, 1e-9);
    EXPECT_LT(m.angle_distortion_max, 1e-9);
    EXPECT_EQ(m.flipped_triangles, 0);
    EXPECT_EQ(m.charts, 1);
    EXPECT_EQ(m.evaluated_triangles, grid.num_faces());
  }
}

TEST(UvMetrics, AnisotropicStretchHasKnownSingularValues) {
  const mesh::TriMesh grid = mesh::make_grid(4, 4);
  Eigen::MatrixXd uv = planar_uv(grid);
  uv.col(0) *= 4.0;  // s = (4, 1) before normalization; k = 1/2 gives (2, 1/2)
  const UvMetrics m = uv_metrics(grid, uv);
  EXPECT_NEAR(m.uv_scale, 0.5, 1e-12);
  EXPECT_NEAR(m.conformal_mean, 4.0, 1e-9);
  EXPECT_NEAR(m.area_distortion_mean, 1.0, 1e-9);
  EXPECT_NEAR(m.stretch_l2, std::sqrt((4.0 + 0.25) / 2), 1e-9);  // 1/s2 = 2, 1/s1 = 1/2
  EXPECT_NEAR(m.symmetric_dirichlet_mean, (4 + 0.25 + 0.25 + 4) / 4, 1e-9);
}

TEST(UvMetrics, FlipsAndConvention) {
  const mesh::TriMesh grid = mesh::make_grid(4, 4);
  Eigen::MatrixXd uv = planar_uv(grid);
  // Fold one interior vertex across its neighbours: some of its triangles flip.
  uv.row(6) << 0.6, 0.6;
  const UvMetrics folded = uv_metrics(grid, uv);
  EXPECT_GT(folded.flipped_triangles, 0);
  EXPECT_LT(folded.flipped_triangles, grid.num_faces() / 2);
  // Mirroring the whole chart flips nothing: flips count against the chart's majority.
  Eigen::MatrixXd mirrored = planar_uv(grid);
  mirrored.col(1) *= -1;
  EXPECT_EQ(uv_metrics(grid, mirrored).flipped_triangles, 0);
  EXPECT_EQ(uv_metrics(grid, mirrored, false).flipped_triangles, 0);
}

TEST(UvMetrics, PerFaceValuesAreWhatTheMetricsAggregate) {
  const mesh::TriMesh grid = mesh::make_grid(4, 4);
  Eigen::MatrixXd uv = planar_uv(grid);
  uv.row(6) << 0.6, 0.6;  // folded as above
  uv.col(0) *= 2.0;
  const UvMetrics m = uv_metrics(grid, uv);
  const FaceDistortions faces = face_distortions(grid, uv);
  ASSERT_EQ(static_cast<int>(faces.faces.size()), grid.num_faces());
  EXPECT_EQ(faces.uv_scale, m.uv_scale);
  int flipped = 0, corners = 0;
  double angle = 0, area = 0, weight = 0;
  for (const FaceDistortion& f : faces.faces) {
    ASSERT_TRUE(f.evaluated);
    flipped += f.flipped;
    for (double e : f.angle_error) angle += e, ++corners;
    area += f.area * std::max(f.s1 * f.s2, 1 / (f.s1 * f.s2));
    weight += f.area;
  }
  EXPECT_EQ(flipped, m.flipped_triangles);
  EXPECT_GT(flipped, 0);
  EXPECT_NEAR(angle / corners, m.angle_distortion_mean, 1e-12);
  EXPECT_NEAR(area / weight, m.area_distortion_mean, 1e-12);
}

}  // namespace
}  // namespace abf
