#pragma once
// Atlas packing: all charts at one texel density, rotated (never mirrored) and placed into
// [0,1]^2 for a given resolution with a padding between charts.
#include <Eigen/Core>
#include <functional>

#include "seams/mesh.h"

namespace texture {

struct PackOptions {
  int resolution = 2048;        // texels per side of the square atlas
  int padding = 4;              // texels: minimum gap between the texels any two charts touch
                                // (and half of it to the atlas border)
  bool allow_rotation = true;   // rotate charts (minimum-area box, then 90-degree steps)
  double scale_tolerance = 0.005; // relative: the scale search stops when the largest packing
                                  // scale is bracketed this tightly
  std::function<bool(double)> progress; // optional: fraction done in [0,1]; return false to cancel
};

struct PackResult {
  Eigen::MatrixXd UV;         // #V x 2 in [0,1]^2, glTF convention (origin top-left, v down);
                              // charts are rotated, never mirrored: a ccw face keeps a negative
                              // raw signed UV area
  double utilization = 0.0;   // chart UV area / atlas area
  int charts = 0;
  double texel_density = 0.0; // texels per 3D unit of length
  Eigen::VectorXi face_chart; // #F chart id, 0..charts-1 in order of first face
  int scale_iterations = 0;   // packings tried by the scale search
  bool cancelled = false;     // progress returned false: UV is empty
};

// Packs the charts of cut_mesh (each connected component of F, faces joined through shared
// vertices, is one chart) whose flattening UV (#V x 2, math convention: v up, ccw faces with
// positive signed area) is at isometric scale up to a per-chart factor. Each chart is first
// scaled so its UV area equals its 3D area (one texel density for all), rotated to its
// minimum-area bounding box, and then placed, largest box first, by a first-fit search over
// a texel bitmap of the atlas (scanline order: lowest row, then lowest column, over the four
// 90-degree rotations), using each chart's conservative texel footprint dilated by the
// padding, so charts fill the holes and concavities others leave. A search over the global scale finds the largest
// scale at which everything fits. The output is deterministic (integer placement, no
// threads). Mirrored (cw) faces in UV stay mirrored; the packer adds no reflection.
// Throws seams::InvalidInput for resolution < 8, padding < 0, UV not #V x 2, non-finite UVs,
// or when not even one texel per chart fits.
PackResult pack_charts(const seams::TriMesh& cut_mesh, const Eigen::MatrixXd& UV,
                       const PackOptions& options = {});

}  // namespace texture
