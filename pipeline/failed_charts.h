#pragma once
// Charts the real layout left far above the distortion bound: ABF++ not converging, an LSCM
// that flipped, a convex embedding far from isometric. The predictor cannot see why (it
// predicts such a chart well within the bound), so growing seams by it leaves the chart as
// it is, round after round. Instead each is cut in two at its narrowest neck, on its own
// layout (atlas::split_at_neck), so that the next round flattens two smaller charts; the
// cut is kept only when every chart of the new cut is still a disk.
#include <Eigen/Core>
#include <vector>

#include "pipeline/prepare.h"
#include "seams/cut_mesh.h"

namespace pipeline {

struct FailedChartOptions {
  // A chart fails when its E_d (area-weighted, at the layout's common scale) exceeds
  // 4 + excess_factor x (bound - 4), or when it flips a triangle.
  double excess_factor = 10.0;
  int min_faces = 16;  // smaller charts are left as they are: too few faces to cut well
};

// The E_d above which a chart fails under the bound max_distortion.
double failed_chart_energy(double max_distortion, const FailedChartOptions& options);

struct FailedChartSplit {
  int failed_charts = 0;  // charts found above the threshold
  int split_charts = 0;   // of them, cut in two
  double cut_length = 0.0;  // 3D length of the edges added (model units)
};

// The charts of `cut` (faces in the surface's order), laid out as uv (#V of cut.mesh x 2,
// math convention, as abf::flatten and the refinement give it). Adds the failed charts' cuts
// to is_seam_edge (#E of prepared.topology).
FailedChartSplit split_failed_charts(const PreparedSurface& prepared, const seams::CutMesh& cut,
                                     const Eigen::MatrixXd& uv, double max_distortion,
                                     std::vector<bool>& is_seam_edge, const FailedChartOptions& options = {});

}  // namespace pipeline
