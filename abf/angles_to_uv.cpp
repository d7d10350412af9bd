#include "abf/angles_to_uv.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "abf/sparse_cholesky.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace abf {

namespace {

// Two boundary vertices far apart in 3D (two farthest-point sweeps over the boundary).
void pick_pins(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, int pins[2]) {
  std::vector<int> boundary;
  for (int v = 0; v < chart.num_vertices(); ++v)
    if (topo.vertex_corner(v) >= 0 && topo.boundary_vertex[v]) boundary.push_back(v);
  if (boundary.size() < 2) throw mesh::InvalidInput("abf::angles_to_uv: chart has no boundary (not a disk)");
  auto farthest = [&](int from) {
    int best = boundary[0];
    double best_d = -1.0;
    for (int v : boundary) {
      const double d = (chart.V.row(v) - chart.V.row(from)).squaredNorm();
      if (d > best_d && v != from) best_d = d, best = v;
    }
    return best;
  };
  pins[0] = farthest(boundary[0]);
  pins[1] = farthest(pins[0]);
}

}  // namespace

void finish_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, bool isometric_scale,
                   Layout& layout) {
  const Eigen::MatrixXi& F = chart.F;
  const int nf = chart.num_faces(), nv = chart.num_vertices();
  auto signed_area = [&](int f) {
    return mesh::signed_area_2d(layout.UV.row(F(f, 0)).transpose(), layout.UV.row(F(f, 1)).transpose(),
                                 layout.UV.row(F(f, 2)).transpose());
  };
  double uv_area = 0.0;
  for (int f = 0; f < nf; ++f) uv_area += signed_area(f);
  if (isometric_scale) {
    const double area3d = mesh::face_areas(chart).sum();
    const double scale = (uv_area != 0.0 && area3d > 0.0) ? std::sqrt(area3d / std::abs(uv_area)) : 1.0;
    Eigen::RowVector2d low = Eigen::RowVector2d::Constant(std::numeric_limits<double>::infinity());
    for (int v = 0; v < nv; ++v)
      if (topo.vertex_corner(v) >= 0) low = low.cwiseMin(layout.UV.row(v));
    for (int v = 0; v < nv; ++v)
      if (topo.vertex_corner(v) >= 0) layout.UV.row(v) = (layout.UV.row(v) - low) * scale;
    uv_area *= scale * scale;
  }
  layout.signed_area = uv_area;
  for (int f = 0; f < nf; ++f) {
    const bool degenerate3d = mesh::is_degenerate_triangle(
        chart.V.row(F(f, 0)).transpose(), chart.V.row(F(f, 1)).transpose(), chart.V.row(F(f, 2)).transpose());
    if (!degenerate3d && !(signed_area(f) > 0.0)) ++layout.flipped_triangles;
  }
}

Layout angles_to_uv(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                    const Eigen::VectorXd& corner_angles, const LayoutOptions& options,
                    const std::vector<int>& vertex_rank) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXi& F = chart.F;
  const int nf = chart.num_faces(), nv = chart.num_vertices();
  if (nf == 0) throw mesh::InvalidInput("abf::angles_to_uv: chart has no faces");
  if (corner_angles.size() != 3 * nf)
    throw mesh::InvalidInput("abf::angles_to_uv: " + std::to_string(corner_angles.size()) +
                              " corner angles for " + std::to_string(nf) + " faces, expected 3F");
  for (int c = 0; c < 3 * nf; ++c)
    if (!std::isfinite(corner_angles(c)))
      throw mesh::InvalidInput("abf::angles_to_uv: corner angle " + std::to_string(c) + " is not finite");

  Layout layout;
  pick_pins(chart, topo, layout.pinned);

  // Unknowns: (u, v) of every used, unpinned vertex.
  std::vector<int> id(nv, -1);
  int unknowns = 0;
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0 && v != layout.pinned[0] && v != layout.pinned[1]) id[v] = unknowns++;
  auto pin_of = [&](int v) { return v == layout.pinned[0] ? 0 : (v == layout.pinned[1] ? 1 : -1); };

  const Eigen::MatrixXi edge_nodes = unknown_edges(topo.EV, id);
  // The 2x2 blocks of this system are all of the form [a -b; b a]: it is solved as a
  // Hermitian system in z = u + i v (half the flops of the real 2n x 2n one).
  HermitianPattern pattern = hermitian_pattern(unknowns, edge_nodes);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * unknowns);  // (re, im) per unknown
  const std::complex<double> pin_z[2] = {{0.0, 0.0}, {1.0, 0.0}};

  // Adds h = H(a, b) coupling vertex a (row) to vertex b (column), a != b, along edge e:
  // into the matrix when both are unknowns, into the right-hand side (-h z_b, or
  // -conj(h) z_a) when one is pinned.
  auto couple = [&](int e, int a, int b, std::complex<double> h) {
    const int ia = id[a], ib = id[b];
    std::complex<double> moved;
    int row = -1;
    if (ia >= 0 && ib >= 0) {
      add_edge_value(pattern, edge_nodes, e, edge_nodes(e, 0) == ia ? h : std::conj(h));
      return;
    }
    if (ia >= 0) {
      moved = -h * pin_z[pin_of(b)], row = ia;
    } else if (ib >= 0) {
      moved = -std::conj(h) * pin_z[pin_of(a)], row = ib;
    } else {
      return;
    }
    rhs(2 * row) += moved.real();
    rhs(2 * row + 1) += moved.imag();
  };

  const double lo = options.min_angle, hi = mesh::kPi - options.min_angle;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      // Edge opposite corner k: halfedge 3f + k+1 from F(f, k+1) to F(f, k+2).
      const double angle = std::clamp(corner_angles(3 * f + k), lo, hi);
      const double w = 0.25 * std::cos(angle) / std::sin(angle);
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      if (id[a] >= 0) add_node_value(pattern, id[a], w);
      if (id[b] >= 0) add_node_value(pattern, id[b], w);
      couple(topo.FE(f, (k + 1) % 3), a, b, -w);
    }
  }
  // Minus the signed area, 1/2 sum over boundary halfedges a -> b of (u_a v_b - u_b v_a):
  // the real block [0 -1/4; 1/4 0], i.e. i/4.
  for (int c = 0; c < 3 * nf; ++c) {
    if (topo.twin(c) >= 0) continue;
    const int a = F(c / 3, c % 3), b = F(c / 3, (c % 3 + 1) % 3);
    couple(topo.FE(c / 3, c % 3), a, b, {0.0, 0.25});
  }

  SparseCholesky cholesky;
  cholesky.analyze(pattern.matrix, unknown_rank(vertex_rank, id, unknowns));
  cholesky.factorize(pattern.matrix);
  const Eigen::VectorXd x = cholesky.solve(rhs);

  layout.UV = Eigen::MatrixXd::Zero(nv, 2);
  for (int v = 0; v < nv; ++v) {
    if (id[v] >= 0)
      layout.UV.row(v) = x.segment<2>(2 * id[v]).transpose();
    else if (pin_of(v) >= 0)
      layout.UV.row(v) << pin_z[pin_of(v)].real(), pin_z[pin_of(v)].imag();
  }

  finish_layout(chart, topo, options.isometric_scale, layout);
  layout.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return layout;
}

}  // namespace abf
