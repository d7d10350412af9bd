#pragma once
// glTF stores UVs as 32-bit floats. Rounding can invert a sliver whose UV is a fraction of
// a float step wide (2CylinderEngine: a 3D sliver with a 2e-7-long UV edge), so the judge
// of the written file would see a flip the double-precision layout does not have. The UVs
// are rounded here, where the atlas is made, and such faces repaired, so the written file
// and every metric computed from PackResult::UV see the same values.
#include <Eigen/Core>

namespace atlas {

struct SnapResult {
  int repaired = 0;    // faces that rounding inverted or collapsed, fixed by moving one of
                       // their vertices by at most kMaxSnapSteps float steps
  int unrepaired = 0;  // such faces left inverted (no move kept every face around it)
};

constexpr int kMaxSnapSteps = 4;

// F: #F x 3 into UV's rows. UV: #V x 2, rounded in place to float values. A face counts when
// its signed UV area before rounding has the sign `sign` (+1 or -1: the orientation every
// face should have); its orientation after rounding is then restored if a move of one of its
// vertices, by 1..kMaxSnapSteps float steps along u, v or a diagonal, gives it that sign
// again without taking it from any other face of that vertex.
SnapResult snap_uv_to_float(const Eigen::MatrixXi& F, Eigen::MatrixXd& UV, int sign);

}  // namespace atlas
