#pragma once
// The last-resort layout of a disk that cannot flip: Tutte's barycentric embedding (Tutte
// 1963, Floater 2003). The boundary loop goes onto a circle, spaced by 3D arc length (a
// strictly convex polygon); every interior vertex is the weighted mean of its neighbours,
// with symmetric positive weights 1 / (3D edge length). By Tutte's and Floater's theorems
// such a map of a triangulated disk onto a strictly convex polygon is one-to-one: no
// triangle flips, whatever the mesh (CAD slivers, needles) — in exact arithmetic; the result's
// flips are counted as for every layout. Its distortion is high (it ignores the 3D shape
// beyond edge lengths): abf::flatten uses it only when ABF++ and LSCM both flip triangles,
// so the length refinement (abf/refine_lengths.h), which needs a flip-free start and keeps
// it flip-free, can take it from there. Solved with CHOLMOD as one Hermitian (here real)
// system in u + i v.
#include "abf/angles_to_uv.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// chart: one connected disk; topo: its edge topology. options.isometric_scale as for
// angles_to_uv (min_angle is not used).
// Throws mesh::InvalidInput when the chart has no faces or not exactly one boundary loop,
// mesh::SolverFailure when the system cannot be factorized.
Layout convex_embedding(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                        const LayoutOptions& options = {});

}  // namespace abf
