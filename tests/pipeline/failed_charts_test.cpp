// Charts far above the bound are cut in two between rounds (pipeline/failed_charts.h).
#include <gtest/gtest.h>

#include <algorithm>

#include "abf/flatten.h"
#include "pipeline/cut_surface.h"
#include "pipeline/failed_charts.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace pipeline {
namespace {

struct Hemisphere {
  PreparedSurface prepared;
  CutSurface cut;
  abf::Flattening flat;
};

Hemisphere flattened_hemisphere() {
  io::Model model;
  model.mesh = mesh::make_hemisphere(12, 24);
  model.source = "generated";
  Hemisphere h{prepare_surface(model), {}, {}};
  h.cut = cut_surface(h.prepared);  // a disk already: no seam
  h.flat = abf::flatten(h.cut.cut.mesh);
  return h;
}

int count(const std::vector<bool>& v) { return static_cast<int>(std::count(v.begin(), v.end(), true)); }

TEST(FailedCharts, AChartWithinTheBoundStaysWhole) {
  const Hemisphere h = flattened_hemisphere();
  std::vector<bool> seam = h.cut.seams.is_seam_edge;
  const FailedChartSplit split = split_failed_charts(h.prepared, h.cut.cut, h.flat.UV, 4.1, seam);
  EXPECT_EQ(split.failed_charts, 0);
  EXPECT_EQ(split.split_charts, 0);
  EXPECT_EQ(seam, h.cut.seams.is_seam_edge);
}

// The same chart squashed 20x along u (E_d about 40): cut in two, into two disks.
TEST(FailedCharts, AChartFarAboveTheBoundIsCutIntoTwoDisks) {
  const Hemisphere h = flattened_hemisphere();
  Eigen::MatrixXd squashed = h.flat.UV;
  squashed.col(0) *= 0.05;
  std::vector<bool> seam = h.cut.seams.is_seam_edge;
  const FailedChartSplit split = split_failed_charts(h.prepared, h.cut.cut, squashed, 4.1, seam);
  EXPECT_EQ(split.failed_charts, 1);
  EXPECT_EQ(split.split_charts, 1);
  EXPECT_GT(count(seam), 0);
  EXPECT_GT(split.cut_length, 0.0);
  const seams::CutMesh cut = seams::cut_mesh(h.prepared.surface, h.prepared.topology, seam);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(cut.mesh.F, cut.mesh.num_vertices());
  EXPECT_TRUE(all_disks(topo, cut.mesh.F));
  int charts = 0;
  mesh::face_components(topo, &charts);
  EXPECT_EQ(charts, 2);
  // Under a looser bound (threshold 4 + 10 x 50) the same layout passes.
  std::vector<bool> loose = h.cut.seams.is_seam_edge;
  EXPECT_EQ(split_failed_charts(h.prepared, h.cut.cut, squashed, 54.0, loose).failed_charts, 0);
}

}  // namespace
}  // namespace pipeline
