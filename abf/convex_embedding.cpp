#include "abf/convex_embedding.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "abf/sparse_cholesky.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace abf {

Layout convex_embedding(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                        const LayoutOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int nv = chart.num_vertices();
  if (chart.num_faces() == 0) throw mesh::InvalidInput("abf::convex_embedding: chart has no faces");
  const std::vector<std::vector<int>> loops = mesh::boundary_loops(topo, chart.F);
  if (loops.size() != 1)
    throw mesh::InvalidInput("abf::convex_embedding: chart has " + std::to_string(loops.size()) +
                              " boundary loops, expected 1 (a disk)");
  const std::vector<int>& loop = loops[0];

  // Edge lengths with a floor relative to the mesh size, so coincident vertices keep the
  // weights finite (and positive, which is all the theorem needs).
  const double floor = 1e-12 * mesh::mean_edge_length(chart);
  auto length = [&](int a, int b) { return std::max((chart.V.row(a) - chart.V.row(b)).norm(), floor); };

  // Boundary on the unit circle by arc length.
  std::vector<std::complex<double>> z(nv, {0.0, 0.0});
  std::vector<int> id(nv, -1);
  {
    std::vector<double> arc(loop.size() + 1, 0.0);
    for (size_t i = 0; i < loop.size(); ++i) arc[i + 1] = arc[i] + length(loop[i], loop[(i + 1) % loop.size()]);
    for (size_t i = 0; i < loop.size(); ++i) z[loop[i]] = std::polar(1.0, 2.0 * mesh::kPi * arc[i] / arc.back());
  }
  std::vector<bool> on_boundary(nv, false);
  for (int v : loop) on_boundary[v] = true;
  int interior = 0;
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0 && !on_boundary[v]) id[v] = interior++;

  const Eigen::MatrixXi edge_nodes = unknown_edges(topo.EV, id);
  HermitianPattern pattern = hermitian_pattern(interior, edge_nodes);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * interior);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.EV(e, 0), b = topo.EV(e, 1);
    const double w = 1.0 / length(a, b);
    if (id[a] >= 0) add_node_value(pattern, id[a], w);
    if (id[b] >= 0) add_node_value(pattern, id[b], w);
    if (id[a] >= 0 && id[b] >= 0) {
      add_edge_value(pattern, edge_nodes, e, -w);
    } else if (id[a] >= 0 || id[b] >= 0) {  // the boundary neighbour moves to the right-hand side
      const int row = id[a] >= 0 ? id[a] : id[b];
      const std::complex<double> fixed = w * z[id[a] >= 0 ? b : a];
      rhs(2 * row) += fixed.real();
      rhs(2 * row + 1) += fixed.imag();
    }
  }
  SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix);
  cholesky.factorize(pattern.matrix);
  const Eigen::VectorXd x = cholesky.solve(rhs);

  Layout layout;
  layout.UV = Eigen::MatrixXd::Zero(nv, 2);
  for (int v = 0; v < nv; ++v) {
    const std::complex<double> p = id[v] >= 0 ? std::complex<double>(x(2 * id[v]), x(2 * id[v] + 1)) : z[v];
    if (topo.vertex_corner(v) >= 0) layout.UV.row(v) << p.real(), p.imag();
  }
  // The loop's direction decides the orientation: mirror once if the faces came out cw.
  double area = 0.0;
  for (int f = 0; f < chart.num_faces(); ++f)
    area += mesh::signed_area_2d(layout.UV.row(chart.F(f, 0)).transpose(), layout.UV.row(chart.F(f, 1)).transpose(),
                                  layout.UV.row(chart.F(f, 2)).transpose());
  if (area < 0.0) layout.UV.col(1) *= -1.0;
  layout.pinned[0] = loop[0];
  finish_layout(chart, topo, options.isometric_scale, layout);
  layout.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return layout;
}

}  // namespace abf
