#pragma once
// Self-overlap of a chart's boundary in UV: the check of RefineOptions::check_boundary_overlap.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace abf {

// segments: the chart's boundary edges as pairs of rows of UV (#V x 2). True when two of
// them that share no vertex intersect (touching included).
bool boundary_overlaps(const std::vector<std::pair<int, int>>& segments, const Eigen::MatrixXd& UV);

}  // namespace abf
