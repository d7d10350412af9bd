#pragma once
// The rotation that puts a point set's minimum-area bounding box axis-aligned: the atlas turns
// each chart by it before packing, so that its box wastes the least.
#include <Eigen/Core>
#include <vector>

namespace atlas {

// The angle whose rotation by -angle puts the points' minimum-area bounding box axis-aligned
// (that box has a side on an edge of their convex hull, Freeman & Shapira 1975).
double min_area_box_angle(const std::vector<Eigen::Vector2d>& pts);

}  // namespace atlas
