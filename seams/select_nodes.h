#pragma once
// Curvature-based node selection of Sheffer 2002, §2: the interior nodes the seams must
// pass through.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace seams {

struct SelectOptions {
  double c0_threshold = 0.9;    // C~0: select when C0 < C~0 (paper: 0.9)
  double c00_threshold = 0.95;  // C~00 > C~0: candidates for the region test when C~0 < C0 < C~00 (paper: 0.95)
  double cr_threshold = 0.9;    // C~r: a candidate is selected when Cr < C~r (paper: 0.9)
  double r = 1.0;               // region magnitude: R = r * longest edge at the node (unitless, >= 0)
  bool select_saddles = false;  // also select nodes with angle excess as large: C0 > 1 / C~0 (not in the paper)
};

struct Selection {
  // Per vertex (#V). Boundary vertices and vertices no face uses have NaN in C0 and Cr
  // (the measures are defined at interior nodes only) and are never selected here;
  // compute_seams makes every boundary node a terminal anyway.
  Eigen::VectorXd C0;           // sum of the face angles at the node / 2 pi (1 on a plane)
  Eigen::VectorXd Cr;           // region curvature: sum of the angles tau_j / 2 pi (see below)
  std::vector<bool> selected;   // the set S' of §2
  int num_selected = 0;
  int saddles_selected = 0;     // of num_selected, nodes selected only by select_saddles
};

// C0(n) = sum of the corner angles at interior node n / 2 pi.
// Cr(n): R = r * (longest edge at n). The region Mr(n) is grown from the faces around n
// across edges, taking a face when all three of its nodes lie within Euclidean distance
// R of n, up to a relative 1e-9 so that exact ties count as inside at any scale (the
// faces around n are always in, so r <= 1 gives the one-ring). For each
// boundary edge (a, b) of Mr(n) (an edge with exactly one side in Mr(n), or a mesh
// boundary edge) tau = angle at n of the triangle (n, a, b); Cr(n) = sum tau / 2 pi.
// r = 0 gives Cr = C0. Cr is computed at every interior node.
// Selection (§2, strict inequalities as in the paper): C0 < C~0, or C~0 < C0 < C~00
// and Cr < C~r; with select_saddles also C0 > 1 / C~0.
// Preconditions: topo = build_edge_topology(mesh.F, mesh.num_vertices()).
// Throws InvalidInput when topo does not match mesh or an option is out of range
// (r < 0 or non-finite, thresholds not in (0, 1] or C~00 < C~0).
Selection select_nodes(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SelectOptions& options = {});

}  // namespace seams
