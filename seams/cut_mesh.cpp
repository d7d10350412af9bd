#include "seams/cut_mesh.h"

#include <string>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"

namespace seams {

CutMesh cut_mesh(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const std::vector<bool>& is_seam_edge) {
  const int nf = mesh.num_faces(), nv = mesh.num_vertices();
  if (topo.num_faces() != nf || topo.num_vertices != nv)
    throw mesh::InvalidInput("cut_mesh: topology has " + std::to_string(topo.num_faces()) + " faces and " +
                       std::to_string(topo.num_vertices) + " vertices, mesh " + std::to_string(nf) + " and " +
                       std::to_string(nv));
  if (static_cast<int>(is_seam_edge.size()) != topo.num_edges())
    throw mesh::InvalidInput("cut_mesh: " + std::to_string(is_seam_edge.size()) + " seam flags for " +
                       std::to_string(topo.num_edges()) + " edges");

  // Corners at the same vertex across an uncut interior edge belong to one wedge:
  // halfedge c runs a -> b, its twin t runs b -> a, so corner c and next(t) sit at a,
  // next(c) and t at b.
  mesh::DisjointSets wedges(3 * nf);
  for (int c = 0; c < 3 * nf; ++c) {
    const int t = topo.twin(c);
    if (t < c || is_seam_edge[topo.FE(c / 3, c % 3)]) continue;
    wedges.unite(c, mesh::next_corner(t));
    wedges.unite(mesh::next_corner(c), t);
  }
  CutMesh out;
  Eigen::VectorXi wedge_vertex = Eigen::VectorXi::Constant(3 * nf, -1);
  std::vector<int> to_original;
  out.mesh.F.resize(nf, 3);
  for (int c = 0; c < 3 * nf; ++c) {
    const int root = wedges.find(c);
    if (wedge_vertex(root) < 0) {
      wedge_vertex(root) = static_cast<int>(to_original.size());
      to_original.push_back(mesh.F(c / 3, c % 3));
    }
    out.mesh.F(c / 3, c % 3) = wedge_vertex(root);
  }
  const int n_out = static_cast<int>(to_original.size());
  out.to_original_vertex = Eigen::Map<const Eigen::VectorXi>(to_original.data(), n_out);
  const auto gather = [&](const Eigen::MatrixXd& A) {
    Eigen::MatrixXd B(n_out, A.cols());
    for (int i = 0; i < n_out; ++i) B.row(i) = A.row(to_original[i]);
    return B;
  };
  const auto check_rows = [nv](const Eigen::MatrixXd& A, const std::string& what) {
    if (A.size() > 0 && A.rows() != nv)
      throw mesh::InvalidInput("cut_mesh: " + what + " has " + std::to_string(A.rows()) + " rows for " +
                         std::to_string(nv) + " vertices");
  };
  check_rows(mesh.N, "N");
  check_rows(mesh.C, "C");
  for (size_t i = 0; i < mesh.UV.size(); ++i) check_rows(mesh.UV[i], "UV set " + std::to_string(i));
  out.mesh.V = gather(mesh.V);
  if (mesh.N.size() > 0) out.mesh.N = gather(mesh.N);
  if (mesh.C.size() > 0) out.mesh.C = gather(mesh.C);
  for (const auto& uv : mesh.UV) out.mesh.UV.push_back(uv.size() > 0 ? gather(uv) : uv);
  out.mesh.face_primitive = mesh.face_primitive;
  std::vector<bool> used(nv, false);
  int n_used = 0;
  for (int v : to_original)
    if (!used[v]) {
      used[v] = true;
      ++n_used;
    }
  out.split_vertices = n_out - n_used;
  return out;
}

}  // namespace seams
