#include "seams/mesh/topology.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <string>

#include "seams/mesh/errors.h"

namespace mesh {
namespace {

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

// Halfedges grouped by undirected edge: sorted (key, corner) pairs. O(n log n), no hashing,
// deterministic order.
std::vector<std::pair<std::uint64_t, int>> sorted_halfedges(const Eigen::MatrixXi& F) {
  std::vector<std::pair<std::uint64_t, int>> halfedges(3 * F.rows());
  for (int c = 0; c < 3 * F.rows(); ++c)
    halfedges[c] = {edge_key(F(c / 3, c % 3), F(c / 3, (c % 3 + 1) % 3)), c};
  std::sort(halfedges.begin(), halfedges.end());
  return halfedges;
}

int corner_vertex(const Eigen::MatrixXi& F, int c) { return F(c / 3, c % 3); }

void check_indices(const Eigen::MatrixXi& F, int num_vertices) {
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= num_vertices)
        throw InvalidInput("build_edge_topology: face " + std::to_string(f) + " uses vertex " +
                           std::to_string(F(f, k)) + ", out of range (" + std::to_string(num_vertices) +
                           " vertices)");
      if (F(f, k) == F(f, (k + 1) % 3))
        throw InvalidInput("build_edge_topology: face " + std::to_string(f) + " repeats vertex " +
                           std::to_string(F(f, k)));
    }
}

// Builds everything and records defects instead of throwing, so manifold_report and
// build_edge_topology share one piece of code.
struct Build {
  EdgeTopology topo;
  ManifoldReport report;
  std::string first_problem;
};

// Edges from the halfedges grouped by undirected edge: EV, EF, FE and twin, with the
// non-manifold and inconsistently oriented edges recorded.
void build_edges(const Eigen::MatrixXi& F, Build& b) {
  EdgeTopology& t = b.topo;
  t.FE.resize(F.rows(), 3);
  t.twin = Eigen::VectorXi::Constant(3 * F.rows(), -1);
  const auto halfedges = sorted_halfedges(F);
  std::vector<std::array<int, 2>> ev, ef;
  ev.reserve(halfedges.size() / 2 + 1);
  ef.reserve(halfedges.size() / 2 + 1);
  for (size_t i = 0; i < halfedges.size();) {
    size_t j = i;
    while (j < halfedges.size() && halfedges[j].first == halfedges[i].first) ++j;
    const int e = static_cast<int>(ev.size());
    const int c0 = halfedges[i].second;
    ev.push_back({corner_vertex(F, c0), corner_vertex(F, next_corner(c0))});
    ef.push_back({c0 / 3, -1});
    for (size_t h = i; h < j; ++h) t.FE(halfedges[h].second / 3, halfedges[h].second % 3) = e;
    if (j - i == 2) {
      const int c1 = halfedges[i + 1].second;
      ef.back()[1] = c1 / 3;
      t.twin(c0) = c1;
      t.twin(c1) = c0;
      if (corner_vertex(F, c1) == corner_vertex(F, c0)) {
        ++b.report.inconsistent_edges;
        if (b.first_problem.empty())
          b.first_problem = "faces " + std::to_string(c0 / 3) + " and " + std::to_string(c1 / 3) +
                            " traverse edge (" + std::to_string(ev.back()[0]) + ", " +
                            std::to_string(ev.back()[1]) + ") the same way (inconsistent orientation)";
      }
    } else if (j - i > 2) {
      ++b.report.non_manifold_edges;
      if (b.first_problem.empty())
        b.first_problem = "edge (" + std::to_string(ev.back()[0]) + ", " + std::to_string(ev.back()[1]) +
                          ") has " + std::to_string(j - i) + " faces (non-manifold)";
    }
    i = j;
  }
  t.EV.resize(static_cast<Eigen::Index>(ev.size()), 2);
  t.EF.resize(static_cast<Eigen::Index>(ef.size()), 2);
  for (size_t e = 0; e < ev.size(); ++e) {
    t.EV(e, 0) = ev[e][0];
    t.EV(e, 1) = ev[e][1];
    t.EF(e, 0) = ef[e][0];
    t.EF(e, 1) = ef[e][1];
  }
}

// Fans: each used vertex needs exactly one, which rotation from vertex_corner must cover.
void build_fans(const Eigen::MatrixXi& F, int num_vertices, Build& b) {
  EdgeTopology& t = b.topo;
  const int num_corners = static_cast<int>(3 * F.rows());
  std::vector<int> incident(num_vertices, 0);
  t.vertex_corner = Eigen::VectorXi::Constant(num_vertices, -1);
  t.boundary_vertex.assign(num_vertices, false);
  std::vector<int> boundary_starts(num_vertices, 0);
  for (int c = 0; c < num_corners; ++c) {
    const int v = corner_vertex(F, c);
    ++incident[v];
    if (t.twin(c) < 0) {
      t.vertex_corner(v) = c;
      t.boundary_vertex[v] = true;
      ++boundary_starts[v];
    } else if (t.vertex_corner(v) < 0) {
      t.vertex_corner(v) = c;
    }
  }
  if (b.report.non_manifold_edges > 0 || b.report.inconsistent_edges > 0) return;  // rotation undefined
  for (int v = 0; v < num_vertices; ++v) {
    if (incident[v] == 0) continue;
    int count = 0;
    const int start = t.vertex_corner(v);
    int c = start;
    do {
      ++count;
      c = t.twin(prev_corner(c));
    } while (c >= 0 && c != start && count <= incident[v]);
    if (count != incident[v] || boundary_starts[v] > 1) {
      ++b.report.non_manifold_vertices;
      if (b.first_problem.empty())
        b.first_problem = "vertex " + std::to_string(v) + " joins several fans of faces (non-manifold vertex)";
    }
  }
}

Build build(const Eigen::MatrixXi& F, int num_vertices) {
  Build b;
  b.topo.num_vertices = num_vertices;
  build_edges(F, b);
  build_fans(F, num_vertices, b);
  return b;
}

}  // namespace

EdgeTopology build_edge_topology(const Eigen::MatrixXi& F, int num_vertices) {
  check_indices(F, num_vertices);
  Build b = build(F, num_vertices);
  if (!b.first_problem.empty()) throw InvalidInput("build_edge_topology: " + b.first_problem + "; run mesh::repair first");
  return std::move(b.topo);
}

ManifoldReport manifold_report(const Eigen::MatrixXi& F, int num_vertices) {
  // Faces with a repeated or invalid index are degenerate, not a manifold question: left out.
  std::vector<int> valid;
  for (int f = 0; f < F.rows(); ++f) {
    bool ok = true;
    for (int k = 0; k < 3; ++k)
      ok = ok && F(f, k) >= 0 && F(f, k) < num_vertices && F(f, k) != F(f, (k + 1) % 3);
    if (ok) valid.push_back(f);
  }
  Eigen::MatrixXi G(static_cast<Eigen::Index>(valid.size()), 3);
  for (size_t i = 0; i < valid.size(); ++i) G.row(i) = F.row(valid[i]);
  return build(G, num_vertices).report;
}

std::vector<int> one_ring_corners(const EdgeTopology& topo, int v) {
  std::vector<int> ring;
  const int start = topo.vertex_corner(v);
  if (start < 0) return ring;
  int c = start;
  do {
    ring.push_back(c);
    c = topo.twin(prev_corner(c));
  } while (c >= 0 && c != start);
  return ring;
}

std::vector<int> one_ring_vertices(const EdgeTopology& topo, const Eigen::MatrixXi& F, int v) {
  std::vector<int> ring;
  for (int c : one_ring_corners(topo, v)) ring.push_back(corner_vertex(F, next_corner(c)));
  if (topo.boundary_vertex[v] && topo.vertex_corner(v) >= 0) {
    const auto corners = one_ring_corners(topo, v);
    ring.push_back(corner_vertex(F, prev_corner(corners.back())));
  }
  return ring;
}

std::vector<std::vector<int>> boundary_loops(const EdgeTopology& topo, const Eigen::MatrixXi& F) {
  std::vector<std::vector<int>> loops;
  std::vector<bool> visited(topo.twin.size(), false);
  for (int c = 0; c < topo.twin.size(); ++c) {
    if (topo.twin(c) >= 0 || visited[c]) continue;
    std::vector<int> loop;
    int h = c;
    while (!visited[h]) {
      visited[h] = true;
      loop.push_back(corner_vertex(F, h));
      h = topo.vertex_corner(corner_vertex(F, next_corner(h)));
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

Eigen::VectorXi face_components(const EdgeTopology& topo, int* num_components) {
  const int nf = topo.num_faces();
  Eigen::VectorXi component = Eigen::VectorXi::Constant(nf, -1);
  int count = 0;
  std::vector<int> stack;
  for (int seed = 0; seed < nf; ++seed) {
    if (component(seed) >= 0) continue;
    component(seed) = count;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int t = topo.twin(3 * f + k);
        if (t >= 0 && component(t / 3) < 0) {
          component(t / 3) = count;
          stack.push_back(t / 3);
        }
      }
    }
    ++count;
  }
  if (num_components) *num_components = count;
  return component;
}

std::vector<ComponentStats> component_stats(const EdgeTopology& topo, const Eigen::MatrixXi& F) {
  int n = 0;
  const Eigen::VectorXi component = face_components(topo, &n);
  std::vector<ComponentStats> stats(n);
  for (int f = 0; f < topo.num_faces(); ++f) ++stats[component(f)].faces;
  for (int e = 0; e < topo.num_edges(); ++e) ++stats[component(topo.EF(e, 0))].edges;
  std::vector<int> vertex_component(topo.num_vertices, -1);
  for (int c = 0; c < 3 * topo.num_faces(); ++c) vertex_component[corner_vertex(F, c)] = component(c / 3);
  for (int v = 0; v < topo.num_vertices; ++v)
    if (vertex_component[v] >= 0) ++stats[vertex_component[v]].vertices;
  for (const auto& loop : boundary_loops(topo, F)) ++stats[vertex_component[loop.front()]].boundary_loops;
  for (auto& s : stats) {
    s.euler_characteristic = s.vertices - s.edges + s.faces;
    s.genus = (2 - s.euler_characteristic - s.boundary_loops) / 2;
  }
  return stats;
}

}  // namespace mesh
