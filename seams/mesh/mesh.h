#pragma once
// The one mesh type of texflat.
//
// Corner convention, used everywhere (angles, residuals, seam flags, UVs of cut
// meshes): corner c = 3*f + k is corner k of face f, at vertex F(f,k). The
// halfedge of corner c runs from F(f,k) to F(f,(k+1)%3); the angle of corner c
// is the interior angle of face f at F(f,k).
#include <Eigen/Core>
#include <vector>

namespace mesh {

struct TriMesh {
  Eigen::MatrixXd V;                 // #V x 3 positions
  Eigen::MatrixXi F;                 // #F x 3 vertex indices, counter-clockwise
  Eigen::MatrixXd N;                 // #V x 3 normals, or empty
  std::vector<Eigen::MatrixXd> UV;   // UV sets, each #V x 2 (TEXCOORD_n), or none
  Eigen::MatrixXd C;                 // #V x 4 linear RGBA vertex colors, or empty
  Eigen::VectorXi face_primitive;    // #F primitive (or material group) id, or empty

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
};

inline int corner_face(int c) { return c / 3; }
inline int corner_index(int c) { return c % 3; }
inline int next_corner(int c) { return 3 * (c / 3) + (c % 3 + 1) % 3; }
inline int prev_corner(int c) { return 3 * (c / 3) + (c % 3 + 2) % 3; }

// Keeps only the faces listed (in that order) and the vertices they use, with all
// per-vertex and per-face attributes. to_old_vertex (#V' entries) maps back.
TriMesh submesh(const TriMesh& mesh, const std::vector<int>& faces,
                std::vector<int>* to_old_vertex = nullptr);

// The faces of each component of faces joined through shared vertices (not only edges: two
// charts touching at one vertex are one component), components in order of first face, each
// component's faces in increasing order. A caller whose parts must share no vertex (no
// unknown) groups by these.
std::vector<std::vector<int>> vertex_connected_faces(const TriMesh& mesh);

}  // namespace mesh
