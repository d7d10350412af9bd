#include "seams/mesh/mesh.h"

#include "seams/mesh/disjoint_sets.h"

namespace mesh {

TriMesh submesh(const TriMesh& mesh, const std::vector<int>& faces, std::vector<int>* to_old_vertex) {
  std::vector<int> new_index(mesh.num_vertices(), -1);
  std::vector<int> old_index;
  TriMesh out;
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(faces[i], k);
      if (new_index[v] < 0) {
        new_index[v] = static_cast<int>(old_index.size());
        old_index.push_back(v);
      }
      out.F(i, k) = new_index[v];
    }
  const auto rows = [&](const Eigen::MatrixXd& M) {
    Eigen::MatrixXd R(static_cast<Eigen::Index>(old_index.size()), M.cols());
    for (size_t i = 0; i < old_index.size(); ++i) R.row(i) = M.row(old_index[i]);
    return R;
  };
  out.V = rows(mesh.V);
  if (mesh.N.rows() == mesh.V.rows()) out.N = rows(mesh.N);
  if (mesh.C.rows() == mesh.V.rows()) out.C = rows(mesh.C);
  for (const auto& uv : mesh.UV) out.UV.push_back(rows(uv));
  if (mesh.face_primitive.size() == mesh.F.rows()) {
    out.face_primitive.resize(static_cast<Eigen::Index>(faces.size()));
    for (size_t i = 0; i < faces.size(); ++i) out.face_primitive(i) = mesh.face_primitive(faces[i]);
  }
  if (to_old_vertex) *to_old_vertex = std::move(old_index);
  return out;
}

std::vector<std::vector<int>> vertex_connected_faces(const TriMesh& mesh) {
  DisjointSets sets(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) sets.unite(mesh.F(f, 0), mesh.F(f, k));
  std::vector<int> component_of_root(mesh.num_vertices(), -1);
  std::vector<std::vector<int>> components;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    int& id = component_of_root[sets.find(mesh.F(f, 0))];
    if (id < 0) {
      id = static_cast<int>(components.size());
      components.emplace_back();
    }
    components[id].push_back(f);
  }
  return components;
}

}  // namespace mesh
