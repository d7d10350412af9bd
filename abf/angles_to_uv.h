#pragma once
// Planar layout of a disk from corner angles by least squares (ABF++, Sheffer et al. 2005,
// section 5), the same system as LSCM (Lévy et al. 2002).
//
// Each triangle's reference shape is built from its three angles by the sine law (edge
// opposite corner k has length proportional to sin alpha_k). The layout minimizes the
// LSCM conformal energy of the map from those reference triangles to the plane,
//   E(UV) = sum_t [ 1/4 sum_k cot(alpha_k) |uv_i - uv_j|^2  -  signed_area(t, UV) ],
// the form LSCM's per-triangle complex residual takes after expansion (its value does
// not depend on each reference triangle's size, so the sine-law ratios are all it needs).
// The area terms add up to the boundary integral, so the matrix is the cotangent
// Laplacian on u and v plus a u-v coupling on boundary edges only. Two boundary vertices
// far apart in 3D are pinned at (0, 0) and (1, 0); the reduced system is SPD and, since
// its 2x2 blocks all have the form [a -b; b a], solved with CHOLMOD as a Hermitian system
// in z = u + i v (abf/sparse_cholesky.h). The minimizer is counter-clockwise
// (positive signed area), never mirrored. Angles exactly compatible with a planar
// triangulation (a converged ABF solve) give that triangulation up to similarity.
#include <Eigen/Core>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

struct LayoutOptions {
  // Scale the result so its total UV area equals the chart's 3D area (isometric scale),
  // and move its bounding box's lower-left corner to (0, 0). Off: the pins stay at
  // (0, 0) and (1, 0).
  bool isometric_scale = true;
  // Radians; angles are clamped to [min_angle, pi - min_angle] before their cotangents
  // are taken, so degenerate 3D triangles (LSCM input) keep the system finite.
  double min_angle = 1e-8;
};

struct Layout {
  Eigen::MatrixXd UV;            // #V x 2 (rows of vertices no face uses are 0)
  int pinned[2] = {-1, -1};      // the two pinned vertices
  double signed_area = 0.0;      // sum of signed UV triangle areas (after scaling)
  int flipped_triangles = 0;     // faces not degenerate in 3D (mesh::is_degenerate_triangle)
                                 // with signed UV area <= 0
  double seconds = 0.0;          // wall time
};

// chart: one connected disk (V #V x 3, F #F x 3 ccw); topo: its edge topology;
// corner_angles: 3F radians (clamped, see LayoutOptions::min_angle).
// Throws mesh::InvalidInput when the chart has no faces or no boundary, or corner_angles
// has the wrong size or non-finite entries; mesh::SolverFailure when the system cannot
// be factorized.
// vertex_rank: optional fill-reducing order of the chart's vertices (abf::fill_reducing_rank
// on topo.EV), shared with the chart's other solves; empty: computed here.
Layout angles_to_uv(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                    const Eigen::VectorXd& corner_angles, const LayoutOptions& options = {},
                    const std::vector<int>& vertex_rank = {});

// The common end of every layout method: with isometric_scale, scales layout.UV so its UV
// area equals the chart's 3D area and moves its bounding box's lower-left corner to (0, 0);
// sets layout.signed_area and layout.flipped_triangles.
void finish_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, bool isometric_scale,
                   Layout& layout);

}  // namespace abf
