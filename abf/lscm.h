#pragma once
// Least Squares Conformal Maps (Lévy, Petitjean, Ray, Maillot 2002): the layout system of
// abf/angles_to_uv.h with the 3D corner angles as the reference shape, which is exactly
// LSCM's per-triangle conformality energy with two pinned boundary vertices.
// The fallback of abf::flatten and the baseline it is compared with.
#include "abf/angles_to_uv.h"
#include "abf/flatten.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// One chart (a connected disk, V #V x 3, F #F x 3 ccw) and its edge topology. Throws as
// angles_to_uv does (vertex_rank too).
Layout lscm(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
            const LayoutOptions& options = {}, const std::vector<int>& vertex_rank = {});

// Every component of a cut mesh by LSCM: flatten() with options.method = Method::lscm
// (same validation, scaling, placement and diagnostics).
Flattening lscm(const mesh::TriMesh& cut_mesh, const AbfOptions& options = {});

}  // namespace abf
