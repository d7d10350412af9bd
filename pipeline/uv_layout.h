#pragma once
// From UVs on the cut surface back to the model: one output vertex per distinct
// (stored model vertex, cut-surface vertex) pair, so the input's own splits (normals,
// old UVs) are kept and the new seams are added.
#include <Eigen/Core>
#include <vector>

#include "pipeline/prepare.h"
#include "seams/cut_mesh.h"
#include "texture/atlas/pack_charts.h"
#include "texture/io/write_gltf.h"

namespace pipeline {

// UV: #V cut x 2 in glTF convention (texture/atlas/pack_charts.h). Faces of the cut mesh are the
// surface's faces in order (seams::cut_mesh keeps them).
io::UvLayout uv_layout(const io::Model& model, const PreparedSurface& prepared,
                            const seams::CutMesh& cut, const Eigen::MatrixXd& UV);

// The cut mesh with the atlas packer's splits (atlas::PackResult::F / to_input_vertex):
// vertices copied with their attributes, faces renumbered, to_original_vertex composed, so that
// packing.UV is per vertex of the result. Returns `cut` unchanged when nothing was split.
seams::CutMesh atlas_cut(const seams::CutMesh& cut, const atlas::PackResult& packing);

// The layout's faces on atlas page `page` (layout.face_page), in order; every face when the
// layout has no pages.
std::vector<int> page_faces(const io::UvLayout& layout, int page);

// Charts laid side by side (abf::flatten's math-convention layout) mapped into [0,1]^2 in
// glTF convention (v down) by one uniform scale, so nothing is mirrored or distorted.
Eigen::MatrixXd unit_square_uv(const Eigen::MatrixXd& math_uv);

}  // namespace pipeline
