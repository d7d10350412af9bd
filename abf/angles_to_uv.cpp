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

// Where the two pinned vertices go.
const std::complex<double> kPinZ[2] = {{0.0, 0.0}, {1.0, 0.0}};

void check_angles(const Eigen::VectorXd& corner_angles, int nf) {
  if (nf == 0) throw mesh::InvalidInput("abf::angles_to_uv: chart has no faces");
  if (corner_angles.size() != 3 * nf)
    throw mesh::InvalidInput("abf::angles_to_uv: " + std::to_string(corner_angles.size()) +
                              " corner angles for " + std::to_string(nf) + " faces, expected 3F");
  for (int c = 0; c < 3 * nf; ++c)
    if (!std::isfinite(corner_angles(c)))
      throw mesh::InvalidInput("abf::angles_to_uv: corner angle " + std::to_string(c) + " is not finite");
}

// Unknowns: (u, v) of every used, unpinned vertex.
struct Unknowns {
  std::vector<int> id;  // per vertex, -1 where not an unknown
  int count = 0;
  int pinned[2] = {-1, -1};
  int pin_of(int v) const { return v == pinned[0] ? 0 : (v == pinned[1] ? 1 : -1); }
};

Unknowns number_unknowns(const mesh::EdgeTopology& topo, int nv, const int pinned[2]) {
  Unknowns u;
  u.pinned[0] = pinned[0];
  u.pinned[1] = pinned[1];
  u.id.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (topo.vertex_corner(v) >= 0 && v != pinned[0] && v != pinned[1]) u.id[v] = u.count++;
  return u;
}

// The 2x2 blocks of this system are all of the form [a -b; b a]: it is solved as a
// Hermitian system in z = u + i v (half the flops of the real 2n x 2n one).
struct System {
  System(const Unknowns& u, const Eigen::MatrixXi& EV)
      : unknowns(u), edge_nodes(unknown_edges(EV, u.id)), pattern(hermitian_pattern(u.count, edge_nodes)),
        rhs(Eigen::VectorXd::Zero(2 * u.count)) {}

  // Adds h = H(a, b) coupling vertex a (row) to vertex b (column), a != b, along edge e:
  // into the matrix when both are unknowns, into the right-hand side (-h z_b, or
  // -conj(h) z_a) when one is pinned.
  void couple(int e, int a, int b, std::complex<double> h) {
    const int ia = unknowns.id[a], ib = unknowns.id[b];
    std::complex<double> moved;
    int row = -1;
    if (ia >= 0 && ib >= 0) {
      add_edge_value(pattern, edge_nodes, e, edge_nodes(e, 0) == ia ? h : std::conj(h));
      return;
    }
    if (ia >= 0) {
      moved = -h * kPinZ[unknowns.pin_of(b)], row = ia;
    } else if (ib >= 0) {
      moved = -std::conj(h) * kPinZ[unknowns.pin_of(a)], row = ib;
    } else {
      return;
    }
    rhs(2 * row) += moved.real();
    rhs(2 * row + 1) += moved.imag();
  }

  const Unknowns& unknowns;
  const Eigen::MatrixXi edge_nodes;
  HermitianPattern pattern;
  Eigen::VectorXd rhs;  // (re, im) per unknown
};

// The cotangent weights of the angles, per edge opposite each corner.
void add_angle_terms(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, const Eigen::VectorXd& corner_angles,
                     const LayoutOptions& options, System& system) {
  const Eigen::MatrixXi& F = chart.F;
  const std::vector<int>& id = system.unknowns.id;
  const double lo = options.min_angle, hi = mesh::kPi - options.min_angle;
  for (int f = 0; f < chart.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      // Edge opposite corner k: halfedge 3f + k+1 from F(f, k+1) to F(f, k+2).
      const double angle = std::clamp(corner_angles(3 * f + k), lo, hi);
      const double w = 0.25 * std::cos(angle) / std::sin(angle);
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      if (id[a] >= 0) add_node_value(system.pattern, id[a], w);
      if (id[b] >= 0) add_node_value(system.pattern, id[b], w);
      system.couple(topo.FE(f, (k + 1) % 3), a, b, -w);
    }
  }
}

// Minus the signed area, 1/2 sum over boundary halfedges a -> b of (u_a v_b - u_b v_a):
// the real block [0 -1/4; 1/4 0], i.e. i/4.
void add_area_terms(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, System& system) {
  const Eigen::MatrixXi& F = chart.F;
  for (int c = 0; c < 3 * chart.num_faces(); ++c) {
    if (topo.twin(c) >= 0) continue;
    const int a = F(c / 3, c % 3), b = F(c / 3, (c % 3 + 1) % 3);
    system.couple(topo.FE(c / 3, c % 3), a, b, {0.0, 0.25});
  }
}

// The solution's (u, v) per unknown, the pins' positions, zero elsewhere.
Eigen::MatrixXd uv_of(const Unknowns& u, const Eigen::VectorXd& x) {
  const int nv = static_cast<int>(u.id.size());
  Eigen::MatrixXd UV = Eigen::MatrixXd::Zero(nv, 2);
  for (int v = 0; v < nv; ++v) {
    if (u.id[v] >= 0)
      UV.row(v) = x.segment<2>(2 * u.id[v]).transpose();
    else if (u.pin_of(v) >= 0)
      UV.row(v) << kPinZ[u.pin_of(v)].real(), kPinZ[u.pin_of(v)].imag();
  }
  return UV;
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
  check_angles(corner_angles, chart.num_faces());

  Layout layout;
  pick_pins(chart, topo, layout.pinned);
  const Unknowns unknowns = number_unknowns(topo, chart.num_vertices(), layout.pinned);
  System system(unknowns, topo.EV);
  add_angle_terms(chart, topo, corner_angles, options, system);
  add_area_terms(chart, topo, system);

  SparseCholesky cholesky;
  cholesky.analyze(system.pattern.matrix, unknown_rank(vertex_rank, unknowns.id, unknowns.count));
  cholesky.factorize(system.pattern.matrix);
  layout.UV = uv_of(unknowns, cholesky.solve(system.rhs));

  finish_layout(chart, topo, options.isometric_scale, layout);
  layout.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return layout;
}

}  // namespace abf
