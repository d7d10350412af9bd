#pragma once
// One flattened chart as a line sweep across its UV layout sees it: the cuts that split a
// chart (at a neck, between parts that overlap) are the interior edges between the faces
// whose UV centroids lie before a line and those after it.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"

namespace atlas {

struct SweepChart {
  struct Interior {
    int a = 0, b = 0;      // local faces on either side of the edge
    double length = 0.0;   // 3D length
    double cost = 0.0;     // what cutting it costs: length x its weight (1 without weights)
  };
  std::vector<int> faces;                              // local face -> id in mesh.F
  std::vector<Eigen::Vector2d> centroid;               // UV centroid per local face
  std::vector<std::array<Eigen::Vector2d, 3>> corner;  // UV corners per local face
  std::vector<double> area;                            // |UV area| per local face
  double total_area = 0.0;
  std::vector<Interior> interior;                      // edges two of the faces share
};

// edge_weight: optional #F x 3, the cost factor (> 0) of edge F(f,k) -> F(f,(k+1)%3), the
// same on both faces of an edge. Throws mesh::InvalidInput naming `who` for a face or vertex
// id out of range or edge_weight of the wrong size.
SweepChart sweep_chart(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                       const std::string& who, const Eigen::MatrixXd* edge_weight = nullptr);

// The faces in order along direction d (by centroid, stable), and the cost of the
// interior edges cut by each position p in [0, n-2]: the line between ranks p and p + 1.
struct Sweep {
  std::vector<int> order;   // rank -> local face
  std::vector<int> rank;    // local face -> rank
  std::vector<double> cut;  // n - 1 entries
};
Sweep sweep_along(const SweepChart& chart, const Eigen::Vector2d& d);

// Direction of the principal axis of the area-weighted face centroids (radians).
double principal_axis(const SweepChart& chart);

// Edge-connected components of the faces that share a side label, as ids of mesh.F, sorted,
// in order of their lowest id: a piece never hangs on a single vertex.
std::vector<std::vector<int>> side_pieces(const SweepChart& chart, const std::vector<int>& side);

// Side 0 or 1 per local face: a minimum cut (costs of the interior edges between the
// sides) with the faces of layer 0 on side 0 and those of layer 1 on side 1; layer -1 is
// free. Boykov-Kolmogorov max flow (Boost.Graph); the source's tree is side 0.
std::vector<int> minimum_cut(const SweepChart& chart, const std::vector<int>& layer);

// 3D length of the interior edges whose faces lie on different sides.
double cut_length(const SweepChart& chart, const std::vector<int>& side);

}  // namespace atlas
