#include "abf/predict_distortion.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include "abf/sparse_cholesky.h"
#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/geometry.h"
#include "seams/shortest_paths.h"

namespace abf {
namespace {

// A row modification runs at memory speed along the elimination tree while a factorization
// runs dense kernels, so a modification's flops count this many times a factorization's;
// the first modification after a factorization also copies the factor into simplicial
// form, at about this many factorization flops per factor entry.
constexpr double kModificationCost = 1.5;
constexpr double kConversionCost = 16.0;

// Cotangent weights per edge (half the cotangents of the opposite angles) and angle defects
// per vertex, skipping degenerate faces (their cotangents are unbounded).
void cotangent_weights_and_defects(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, Eigen::VectorXd& w,
                                   Eigen::VectorXd& defect, Eigen::VectorXd& area) {
  const int nf = mesh.num_faces();
  w = Eigen::VectorXd::Zero(topo.num_edges());
  defect = mesh::angle_defects(mesh);
  area = Eigen::VectorXd::Zero(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p[3] = {mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)), mesh.V.row(mesh.F(f, 2))};
    if (mesh::is_degenerate_triangle(p[0], p[1], p[2])) continue;
    area(f) = mesh::triangle_area(p[0], p[1], p[2]);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      w(topo.FE(f, (k + 1) % 3)) += 0.5 * a.dot(b) / a.cross(b).norm();
    }
  }
}

}  // namespace

struct DistortionPredictor::Impl {
  const mesh::TriMesh& mesh;
  const mesh::EdgeTopology& topo;
  Eigen::VectorXd weight, defect, area;
  SymmetricSparse L;              // upper triangle over all vertices, one entry per edge
  std::vector<int> diag_pos, edge_pos;
  SparseCholesky cholesky{SparseCholesky::FactorUse::row_modifications};
  seams::EdgeGraph ring;             // each vertex's edges and neighbours
  std::vector<bool> factored_fixed;  // the Dirichlet vertices of the factorization as it stands
  double shift = 0.0;
  int full_factorizations = 0;

  Impl(const mesh::TriMesh& m, const mesh::EdgeTopology& t, const std::vector<int>& vertex_rank) : mesh(m), topo(t) {
    cotangent_weights_and_defects(mesh, topo, weight, defect, area);
    build_pattern();
    ring = seams::edge_graph(mesh.num_vertices(), topo.EV, Eigen::VectorXd::Zero(topo.num_edges()));
    cholesky.analyze(L, vertex_rank.empty() ? prediction_rank(mesh, topo) : vertex_rank);
    double total = 0.0;
    for (int e = 0; e < topo.num_edges(); ++e) total += std::abs(weight(e));
    // A chart without any fixed vertex is singular (a closed surface without seams); the
    // small shift makes it solvable with huge scales, so the seam set that leaves one loses.
    shift = 1e-9 * total / std::max(1, topo.num_edges());
  }

  void build_pattern() {
    const int nv = mesh.num_vertices(), ne = topo.num_edges();
    std::vector<std::vector<std::pair<int, int>>> above(nv);  // column j: (row i < j, edge)
    for (int e = 0; e < ne; ++e) {
      const int i = std::min(topo.EV(e, 0), topo.EV(e, 1)), j = std::max(topo.EV(e, 0), topo.EV(e, 1));
      above[j].push_back({i, e});
    }
    L.n = nv;
    L.block_size = 1;
    L.col_start.assign(nv + 1, 0);
    diag_pos.assign(nv, -1);
    edge_pos.assign(ne, -1);
    for (int j = 0; j < nv; ++j) {
      std::sort(above[j].begin(), above[j].end());
      for (const auto& [i, e] : above[j]) {
        edge_pos[e] = static_cast<int>(L.row.size());
        L.row.push_back(i);
      }
      diag_pos[j] = static_cast<int>(L.row.size());
      L.row.push_back(j);
      L.col_start[j + 1] = static_cast<int>(L.row.size());
    }
    L.value.assign(L.row.size(), 0.0);
  }

  // The Laplacian with Dirichlet rows: identity on fixed vertices, the cotangent Laplacian
  // elsewhere (its diagonal keeps the weights to fixed neighbours).
  void factorize(const std::vector<bool>& fixed) {
    std::fill(L.value.begin(), L.value.end(), 0.0);
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int a = topo.EV(e, 0), b = topo.EV(e, 1);
      L.value[diag_pos[a]] += weight(e);
      L.value[diag_pos[b]] += weight(e);
      if (!fixed[a] && !fixed[b]) L.value[edge_pos[e]] = -weight(e);
    }
    for (int v = 0; v < mesh.num_vertices(); ++v) L.value[diag_pos[v]] = fixed[v] ? 1.0 : L.value[diag_pos[v]] + shift;
    cholesky.factorize(L);
    factored_fixed = fixed;
    ++full_factorizations;
  }

  // Column v of the matrix with v free: its diagonal and its free neighbours.
  void free_vertex(int v) {
    std::vector<int> rows = {v};
    std::vector<double> values = {shift};
    for (int k = ring.offsets(v); k < ring.offsets(v + 1); ++k) {
      const int e = ring.edges(k), w = ring.neighbors(k);
      values[0] += weight(e);
      if (!factored_fixed[w]) rows.push_back(w), values.push_back(-weight(e));
    }
    cholesky.restore_row(v, rows, values);
    factored_fixed[v] = false;
  }

  // Moves the factorization to the fixed set `fixed`: row modifications when the vertices
  // that change cost less than a new factorization, else a new factorization.
  void update(const std::vector<bool>& fixed) {
    if (factored_fixed.empty()) return factorize(fixed);
    std::vector<int> now_fixed, now_free;
    double flops = cholesky.modified() ? 0.0 : kConversionCost * cholesky.factor_nonzeros();
    const double budget = cholesky.factor_flops();
    for (int v = 0; v < mesh.num_vertices() && flops <= budget; ++v) {
      if (fixed[v] == factored_fixed[v]) continue;
      (fixed[v] ? now_fixed : now_free).push_back(v);
      flops += kModificationCost * cholesky.modification_flops(v);
    }
    if (flops > budget) return factorize(fixed);
    for (int v : now_fixed) {
      std::vector<int> pattern(ring.neighbors.data() + ring.offsets(v), ring.neighbors.data() + ring.offsets(v + 1));
      cholesky.set_identity_row(v, pattern);
      factored_fixed[v] = true;
    }
    for (int v : now_free) free_vertex(v);
  }

  Eigen::VectorXd solve(const std::vector<bool>& fixed) {
    update(fixed);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(mesh.num_vertices());
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (!fixed[v]) b(v) = -defect(v);
    return cholesky.solve(b);
  }
};

std::vector<int> prediction_rank(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo) {
  return fill_reducing_rank(mesh.num_vertices(), topo.EV, Eigen::MatrixXd(), kPredictionDissectionFrom);
}

DistortionPredictor::DistortionPredictor(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo,
                                         const std::vector<int>& vertex_rank)
    : impl_(std::make_unique<Impl>(mesh, topo, vertex_rank)) {}

DistortionPredictor::~DistortionPredictor() = default;

int DistortionPredictor::factorizations() const { return impl_->full_factorizations; }

DistortionPrediction DistortionPredictor::predict(const std::vector<bool>& is_seam_edge) {
  const Impl& m = *impl_;
  const int nv = m.mesh.num_vertices(), nf = m.mesh.num_faces(), ne = m.topo.num_edges();
  std::vector<bool> fixed(nv, false);
  for (int v = 0; v < nv; ++v) fixed[v] = m.topo.boundary_vertex[v] || m.topo.vertex_corner(v) < 0;
  for (int e = 0; e < ne; ++e)
    if (is_seam_edge[e]) fixed[m.topo.EV(e, 0)] = fixed[m.topo.EV(e, 1)] = true;

  DistortionPrediction out;
  out.u = impl_->solve(fixed);
  for (int v = 0; v < nv; ++v)
    if (fixed[v]) out.u(v) = 0.0;
  ++predictions_;
  out.absorbed = Eigen::VectorXd::Zero(nv);
  for (int e = 0; e < ne; ++e) {
    const int a = m.topo.EV(e, 0), b = m.topo.EV(e, 1);
    if (fixed[a]) out.absorbed(a) += m.weight(e) * (out.u(a) - out.u(b));
    if (fixed[b]) out.absorbed(b) += m.weight(e) * (out.u(b) - out.u(a));
  }
  for (int v = 0; v < nv; ++v) out.absorbed(v) = fixed[v] ? std::abs(out.absorbed(v) + m.defect(v)) : 0.0;

  mesh::DisjointSets sets(nf);
  for (int e = 0; e < ne; ++e)
    if (!m.topo.is_boundary_edge(e) && !is_seam_edge[e]) sets.unite(m.topo.EF(e, 0), m.topo.EF(e, 1));
  out.face_chart.resize(nf);
  std::vector<int> chart_of_root(nf, -1);
  for (int f = 0; f < nf; ++f) {
    int& id = chart_of_root[sets.find(f)];
    if (id < 0) id = out.charts++;
    out.face_chart(f) = id;
  }

  // Each chart is scaled so that its flat area equals its 3D area, as abf::flatten does.
  Eigen::VectorXd scale(nv);  // e^{2u} per vertex
  for (int v = 0; v < nv; ++v) scale(v) = std::exp(2 * std::clamp(out.u(v), -kMaxLogScale, kMaxLogScale));
  Eigen::VectorXd grow(nf), shrink(nf);  // mean of e^{2u} and e^{-2u} over each face's corners
  std::vector<double> chart_area(out.charts, 0.0), chart_flat(out.charts, 0.0);
  for (int f = 0; f < nf; ++f) {
    grow(f) = shrink(f) = 0.0;
    for (int k = 0; k < 3; ++k) {
      grow(f) += scale(m.mesh.F(f, k)) / 3;
      shrink(f) += 1.0 / (3 * scale(m.mesh.F(f, k)));
    }
    chart_area[out.face_chart(f)] += m.area(f);
    chart_flat[out.face_chart(f)] += m.area(f) * grow(f);
  }
  out.face_area = m.area;
  out.face_energy.resize(nf);
  double sum = 0.0, total = 0.0;
  for (int f = 0; f < nf; ++f) {
    const int c = out.face_chart(f);
    const double k2 = chart_flat[c] > 0 ? chart_area[c] / chart_flat[c] : 1.0;
    out.face_energy(f) = 2 * (k2 * grow(f) + shrink(f) / k2);
    sum += m.area(f) * out.face_energy(f);
    total += m.area(f);
  }
  out.energy = total > 0 ? sum / total : 4.0;
  return out;
}

}  // namespace abf
