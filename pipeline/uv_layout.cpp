#include "pipeline/uv_layout.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace pipeline {

io::UvLayout uv_layout(const io::Model& model, const PreparedSurface& prepared,
                            const seams::CutMesh& cut, const Eigen::MatrixXd& UV) {
  io::UvLayout layout;
  const mesh::TriMesh& cm = cut.mesh;
  const int nf = cm.num_faces();
  layout.F.resize(nf, 3);
  layout.face_primitive.resize(nf);
  layout.source_face.resize(nf);
  std::unordered_map<std::uint64_t, int> output_vertex;
  std::vector<int> source;
  std::vector<int> uv_of;
  for (int f = 0; f < nf; ++f) {
    const int model_face = prepared.to_model_face(f);
    const bool flipped = prepared.face_flipped[f];
    layout.source_face(f) = model_face;
    layout.face_primitive(f) = model.mesh.face_primitive.size() ? model.mesh.face_primitive(model_face) : 0;
    for (int k = 0; k < 3; ++k) {
      // The repair swaps corners 1 and 2 of a flipped face.
      const int model_k = flipped && k > 0 ? 3 - k : k;
      const int model_vertex = model.mesh.F(model_face, model_k);
      const int cut_vertex = cm.F(f, k);
      const std::uint64_t key = (static_cast<std::uint64_t>(model_vertex) << 32) | static_cast<std::uint32_t>(cut_vertex);
      auto [it, inserted] = output_vertex.try_emplace(key, static_cast<int>(source.size()));
      if (inserted) {
        source.push_back(model_vertex);
        uv_of.push_back(cut_vertex);
      }
      layout.F(f, k) = it->second;
    }
  }
  layout.source_vertex = Eigen::Map<Eigen::VectorXi>(source.data(), static_cast<Eigen::Index>(source.size()));
  layout.uv.resize(static_cast<Eigen::Index>(uv_of.size()), 2);
  for (size_t i = 0; i < uv_of.size(); ++i) layout.uv.row(i) = UV.row(uv_of[i]);
  return layout;
}

std::vector<int> page_faces(const io::UvLayout& layout, int page) {
  std::vector<int> faces;
  const bool paged = layout.face_page.size() > 0;
  for (Eigen::Index f = 0; f < layout.F.rows(); ++f)
    if (!paged || layout.face_page(f) == page) faces.push_back(static_cast<int>(f));
  return faces;
}

seams::CutMesh atlas_cut(const seams::CutMesh& cut, const atlas::PackResult& packing) {
  const Eigen::VectorXi& from = packing.to_input_vertex;
  if (from.size() == cut.mesh.num_vertices()) return cut;
  auto rows = [&](const Eigen::MatrixXd& M) {
    if (M.rows() != cut.mesh.num_vertices()) return M;
    Eigen::MatrixXd out(from.size(), M.cols());
    for (Eigen::Index i = 0; i < from.size(); ++i) out.row(i) = M.row(from(i));
    return out;
  };
  seams::CutMesh out;
  out.mesh.V = rows(cut.mesh.V);
  out.mesh.N = rows(cut.mesh.N);
  for (const Eigen::MatrixXd& uv : cut.mesh.UV) out.mesh.UV.push_back(rows(uv));
  out.mesh.C = rows(cut.mesh.C);
  out.mesh.F = packing.F;
  out.mesh.face_primitive = cut.mesh.face_primitive;
  out.to_original_vertex.resize(from.size());
  for (Eigen::Index i = 0; i < from.size(); ++i) out.to_original_vertex(i) = cut.to_original_vertex(from(i));
  out.split_vertices = cut.split_vertices + static_cast<int>(from.size() - cut.mesh.num_vertices());
  return out;
}

Eigen::MatrixXd unit_square_uv(const Eigen::MatrixXd& math_uv) {
  Eigen::MatrixXd out(math_uv.rows(), 2);
  if (math_uv.rows() == 0) return out;
  const Eigen::Vector2d lo = math_uv.colwise().minCoeff(), hi = math_uv.colwise().maxCoeff();
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double scale = extent > 0 ? 1.0 / extent : 1.0;
  out.col(0) = (math_uv.col(0).array() - lo.x()) * scale;
  out.col(1) = (hi.y() - math_uv.col(1).array()) * scale;  // v down: a reflection that undoes glTF's own
  return out;
}

}  // namespace pipeline
