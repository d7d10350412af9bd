#include "abf/lscm.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>

#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace {

// Lévy et al. 2002 written out independently: per triangle, local orthonormal 2D
// coordinates, complex residual sum_j E_j U_j / sqrt(4 A) with E_j the edge opposite j,
// two pinned vertices, dense least squares.
Eigen::MatrixXd dense_lscm(const mesh::TriMesh& m, int pin0, int pin1) {
  const int nv = m.num_vertices();
  std::vector<int> id(nv, -1);
  int n = 0;
  for (int v = 0; v < nv; ++v)
    if (v != pin0 && v != pin1) id[v] = n++;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * m.num_faces(), 2 * n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    const Eigen::Vector3d x = (p1 - p0).normalized(), z = (p1 - p0).cross(p2 - p0).normalized(), y = z.cross(x);
    const std::complex<double> q[3] = {{0, 0}, {(p1 - p0).dot(x), 0}, {(p2 - p0).dot(x), (p2 - p0).dot(y)}};
    const double scale = 1.0 / std::sqrt(4.0 * mesh::triangle_area(p0, p1, p2));
    for (int j = 0; j < 3; ++j) {
      const std::complex<double> E = (q[(j + 2) % 3] - q[(j + 1) % 3]) * scale;
      const int v = m.F(f, j);
      // E * (u + i v) = (Er u - Ei v) + i (Ei u + Er v)
      if (id[v] >= 0) {
        A(2 * f, 2 * id[v]) += E.real();
        A(2 * f, 2 * id[v] + 1) -= E.imag();
        A(2 * f + 1, 2 * id[v]) += E.imag();
        A(2 * f + 1, 2 * id[v] + 1) += E.real();
      } else {
        const double u = v == pin0 ? 0.0 : 1.0;  // pins at (0, 0) and (1, 0)
        b(2 * f) -= E.real() * u;
        b(2 * f + 1) -= E.imag() * u;
      }
    }
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  Eigen::MatrixXd UV(nv, 2);
  for (int v = 0; v < nv; ++v)
    UV.row(v) = id[v] >= 0 ? Eigen::RowVector2d(x(2 * id[v]), x(2 * id[v] + 1))
                           : Eigen::RowVector2d(v == pin0 ? 0.0 : 1.0, 0.0);
  return UV;
}

TEST(Lscm, MatchesTheComplexLeastSquaresFormulation) {
  for (const mesh::TriMesh& m : {mesh::make_hemisphere(6, 18), mesh::make_grid(8, 6, 0.3, 2)}) {
    const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
    abf::LayoutOptions options;
    options.isometric_scale = false;
    const abf::Layout l = abf::lscm(m, topo, options);
    const Eigen::MatrixXd expected = dense_lscm(m, l.pinned[0], l.pinned[1]);
    EXPECT_LT((l.UV - expected).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(l.flipped_triangles, 0);
  }
}

TEST(Lscm, WholeMeshOverloadUsesLscmEverywhere) {
  const mesh::TriMesh m = mesh::concatenate(mesh::make_hemisphere(6, 18), mesh::make_disk(3, 10));
  const abf::Flattening r = abf::lscm(m);
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.method_used, abf::Method::lscm);
  for (abf::Method method : r.component_method) EXPECT_EQ(method, abf::Method::lscm);
  EXPECT_EQ(r.iterations, std::vector<int>(2, 0));
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_TRUE(r.UV.allFinite());
}

}  // namespace
