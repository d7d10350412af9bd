#pragma once
// Planar layout of a disk from corner angles by unfolding: triangles placed one after the
// other across edges (breadth first), each from its two placed corners and its angles.
//
// Angles exactly compatible with a planar triangulation give that triangulation up to
// similarity, as angles_to_uv does; unlike its least-squares system this needs no
// factorization, so it also lays out charts whose system is too ill-conditioned to factor
// (a strip 1 x 50,000 triangles: the conformal bending of a long strip is nearly free, so the
// matrix's smallest eigenvalue falls below rounding). Inconsistent angles are not averaged
// out: their error accumulates along the unfolding, so this is the fallback, not the default.
#include <Eigen/Core>

#include "abf/angles_to_uv.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// chart: one connected disk; corner_angles: 3F radians (clamped to [min_angle, pi - min_angle]).
// Ends with finish_layout (isometric scale per options); pinned = the first edge placed.
// Throws mesh::InvalidInput for a chart without faces or corner_angles of the wrong size.
Layout unfold_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                     const Eigen::VectorXd& corner_angles, const LayoutOptions& options = {});

}  // namespace abf
