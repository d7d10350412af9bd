#include "seams/mesh/mesh.h"

#include <gtest/gtest.h>

namespace mesh {
namespace {

// Five triangles: 0 and 1 share an edge, 2 touches 1 at vertex 3 only, 3 stands apart, and 4
// shares an edge with 3.
TriMesh touching_triangles() {
  TriMesh m;
  m.V = Eigen::MatrixXd::Zero(10, 3);
  m.F.resize(5, 3);
  m.F << 0, 1, 2,  //
      1, 3, 2,     //
      3, 4, 5,     //
      6, 7, 8,     //
      7, 9, 8;
  return m;
}

TEST(VertexConnectedFaces, ChartsTouchingAtOneVertexAreOneComponent) {
  const std::vector<std::vector<int>> c = vertex_connected_faces(touching_triangles());
  EXPECT_EQ(c, (std::vector<std::vector<int>>{{0, 1, 2}, {3, 4}}));
}

TEST(VertexConnectedFaces, ComponentsComeInOrderOfFirstFace) {
  TriMesh m = touching_triangles();
  m.F.row(0).swap(m.F.row(3));  // face 0 now in the second group
  const std::vector<std::vector<int>> c = vertex_connected_faces(m);
  EXPECT_EQ(c, (std::vector<std::vector<int>>{{0, 4}, {1, 2, 3}}));
  EXPECT_TRUE(vertex_connected_faces(TriMesh{}).empty());
}

}  // namespace
}  // namespace mesh
