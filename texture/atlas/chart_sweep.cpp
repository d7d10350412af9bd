#include "texture/atlas/chart_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

// GCC 12 reports Boost.Graph's optional edge iterators inside the max flow as possibly
// uninitialized (-Wmaybe-uninitialized, a false positive of its inliner).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#pragma GCC diagnostic pop

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace atlas {
namespace {

void check_face(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, int f, const std::string& who) {
  if (f < 0 || f >= mesh.num_faces()) throw mesh::InvalidInput(who + ": face " + std::to_string(f) + " out of range");
  for (int k = 0; k < 3; ++k) {
    const int v = mesh.F(f, k);
    if (v < 0 || v >= UV.rows() || v >= mesh.num_vertices()) {
      throw mesh::InvalidInput(who + ": face " + std::to_string(f) + " has vertex " + std::to_string(v) +
                               " out of range");
    }
  }
}

std::vector<SweepChart::Interior> interior_edges(const mesh::TriMesh& mesh, const std::vector<int>& faces,
                                                 const Eigen::MatrixXd* edge_weight) {
  // (lower vertex << 32 | upper vertex, 3 local face + corner): one 64-bit key to compare
  // first, in the order (lower, upper, face, corner) would sort in.
  std::vector<std::pair<std::uint64_t, int>> edges;
  edges.reserve(3 * faces.size());
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(faces[i], k), w = mesh.F(faces[i], (k + 1) % 3);
      const auto key = (std::uint64_t(std::uint32_t(std::min(v, w))) << 32) | std::uint32_t(std::max(v, w));
      edges.emplace_back(key, 3 * static_cast<int>(i) + k);
    }
  std::sort(edges.begin(), edges.end());
  std::vector<SweepChart::Interior> out;
  for (size_t e = 0; e + 1 < edges.size(); ++e) {
    if (edges[e].first != edges[e + 1].first) continue;
    const int u = static_cast<int>(edges[e].first >> 32), v = static_cast<int>(edges[e].first & 0xffffffffu);
    const int i = edges[e].second / 3, k = edges[e].second % 3, j = edges[e + 1].second / 3;
    const double length = (mesh.V.row(u) - mesh.V.row(v)).norm();
    out.push_back({i, j, length, edge_weight ? length * (*edge_weight)(faces[i], k) : length});
    ++e;
  }
  return out;
}

}  // namespace

SweepChart sweep_chart(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                       const std::string& who, const Eigen::MatrixXd* edge_weight) {
  if (edge_weight && (edge_weight->rows() != mesh.num_faces() || edge_weight->cols() != 3))
    throw mesh::InvalidInput(who + ": edge weights are " + std::to_string(edge_weight->rows()) + " x " +
                             std::to_string(edge_weight->cols()) + ", expected " + std::to_string(mesh.num_faces()) +
                             " x 3");
  SweepChart c;
  c.faces = faces;
  const size_t n = faces.size();
  c.centroid.resize(n);
  c.corner.resize(n);
  c.area.resize(n);
  for (size_t i = 0; i < n; ++i) {
    check_face(mesh, UV, faces[i], who);
    for (int k = 0; k < 3; ++k) c.corner[i][k] = UV.row(mesh.F(faces[i], k)).transpose();
    const auto& p = c.corner[i];
    c.centroid[i] = (p[0] + p[1] + p[2]) / 3.0;
    c.area[i] = std::abs(mesh::signed_area_2d(p[0], p[1], p[2]));
    c.total_area += c.area[i];
  }
  c.interior = interior_edges(mesh, faces, edge_weight);
  return c;
}

Sweep sweep_along(const SweepChart& chart, const Eigen::Vector2d& d) {
  const int n = static_cast<int>(chart.faces.size());
  Sweep s;
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = chart.centroid[i].dot(d);
  s.order.resize(n);
  std::iota(s.order.begin(), s.order.end(), 0);
  std::stable_sort(s.order.begin(), s.order.end(), [&](int a, int b) { return t[a] < t[b]; });
  s.rank.resize(n);
  for (int r = 0; r < n; ++r) s.rank[s.order[r]] = r;
  // The edge between ranks r1 < r2 is cut by every position p in [r1, r2).
  std::vector<double> diff(std::max(n, 1), 0.0);
  for (const SweepChart::Interior& e : chart.interior) {
    const int r1 = std::min(s.rank[e.a], s.rank[e.b]), r2 = std::max(s.rank[e.a], s.rank[e.b]);
    diff[r1] += e.cost;
    diff[r2] -= e.cost;
  }
  s.cut.resize(std::max(n - 1, 0));
  double cut = 0.0;
  for (int p = 0; p + 1 < n; ++p) s.cut[p] = cut += diff[p];
  return s;
}

double principal_axis(const SweepChart& chart) {
  const size_t n = chart.faces.size();
  if (!(chart.total_area > 0)) return 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) mean += chart.area[i] * chart.centroid[i];
  mean /= chart.total_area;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = chart.centroid[i] - mean;
    const double a = chart.area[i];
    sxx += a * d.x() * d.x(), syy += a * d.y() * d.y(), sxy += a * d.x() * d.y();
  }
  return 0.5 * std::atan2(2.0 * sxy, sxx - syy);
}

std::vector<std::vector<int>> side_pieces(const SweepChart& chart, const std::vector<int>& side) {
  const int n = static_cast<int>(chart.faces.size());
  mesh::DisjointSets sets(n);
  for (const SweepChart::Interior& e : chart.interior)
    if (side[e.a] == side[e.b]) sets.unite(e.a, e.b);
  std::vector<std::pair<int, int>> by_face(n);  // (face id, local): pieces in face order
  for (int i = 0; i < n; ++i) by_face[i] = {chart.faces[i], i};
  std::sort(by_face.begin(), by_face.end());
  std::vector<int> piece_of_root(n, -1);
  std::vector<std::vector<int>> pieces;
  for (const auto& [f, i] : by_face) {
    int& piece = piece_of_root[sets.find(i)];
    if (piece < 0) {
      piece = static_cast<int>(pieces.size());
      pieces.emplace_back();
    }
    pieces[piece].push_back(f);
  }
  return pieces;
}

namespace {

// Only the free faces (layer -1) are vertices of the flow graph: the faces of layer 0 are
// the source itself and those of layer 1 the sink (their sides are given), so a narrow band
// costs its own faces, not the whole chart's.
std::vector<int> flow_nodes(const std::vector<int>& layer, int& free_faces) {
  const int n = static_cast<int>(layer.size());
  std::vector<int> node(n, -1);
  free_faces = 0;
  for (int f = 0; f < n; ++f)
    if (layer[f] != 0 && layer[f] != 1) node[f] = free_faces++;
  for (int f = 0; f < n; ++f)
    if (node[f] < 0) node[f] = layer[f] == 0 ? free_faces : free_faces + 1;
  return node;
}

using FlowGraph = boost::compressed_sparse_row_graph<boost::directedS>;
using FlowArc = boost::graph_traits<FlowGraph>::edge_descriptor;  // (tail, index)

// The flow graph's arcs, both ways for each interior edge between different nodes that is not
// between source and sink, grouped by tail in the order the edges come (a compressed graph:
// one allocation where per-node lists made one per arc on large charts), with each arc's
// capacity and its reverse arc.
struct FlowArcs {
  std::vector<std::pair<std::size_t, std::size_t>> arcs;  // (tail, head), by tail
  std::vector<double> capacity;
  std::vector<FlowArc> reverse;
};

FlowArcs flow_arcs(const SweepChart& chart, const std::vector<int>& node, int nodes) {
  const int source = nodes - 2;
  auto joins = [&](const SweepChart::Interior& e) {
    const int a = node[e.a], b = node[e.b];
    return a != b && !(a >= source && b >= source);  // else within one side, or cut whatever the band does
  };
  std::vector<std::size_t> next(nodes + 1, 0);  // first arc of each tail, then the next free one
  for (const SweepChart::Interior& e : chart.interior)
    if (joins(e)) ++next[node[e.a] + 1], ++next[node[e.b] + 1];
  for (int v = 0; v < nodes; ++v) next[v + 1] += next[v];
  FlowArcs out;
  out.arcs.resize(next[nodes]);
  out.capacity.resize(next[nodes]);
  out.reverse.resize(next[nodes]);
  for (const SweepChart::Interior& e : chart.interior) {
    if (!joins(e)) continue;
    const int a = node[e.a], b = node[e.b];
    const std::size_t ab = next[a]++, ba = next[b]++;
    out.arcs[ab] = {a, b}, out.arcs[ba] = {b, a};
    out.capacity[ab] = out.capacity[ba] = e.cost;
    out.reverse[ab] = FlowArc(b, ba), out.reverse[ba] = FlowArc(a, ab);
  }
  return out;
}

}  // namespace

std::vector<int> minimum_cut(const SweepChart& chart, const std::vector<int>& layer) {
  int free_faces = 0;
  const std::vector<int> node = flow_nodes(layer, free_faces);
  const int nodes = free_faces + 2, source = free_faces, sink = free_faces + 1;
  FlowArcs flow = flow_arcs(chart, node, nodes);
  const FlowGraph g(boost::edges_are_sorted, flow.arcs.begin(), flow.arcs.end(), nodes);
  std::vector<double> residual(flow.arcs.size(), 0.0);
  std::vector<FlowArc> predecessor(nodes);
  std::vector<boost::default_color_type> color(nodes);
  std::vector<long> distance(nodes);
  const auto edge_id = boost::get(boost::edge_index, g);
  const auto vertex_id = boost::get(boost::vertex_index, g);
  boost::boykov_kolmogorov_max_flow(
      g, boost::make_iterator_property_map(flow.capacity.begin(), edge_id),
      boost::make_iterator_property_map(residual.begin(), edge_id),
      boost::make_iterator_property_map(flow.reverse.begin(), edge_id),
      boost::make_iterator_property_map(predecessor.begin(), vertex_id),
      boost::make_iterator_property_map(color.begin(), vertex_id),
      boost::make_iterator_property_map(distance.begin(), vertex_id), vertex_id, source, sink);
  // The source's search tree (black) is one side of a minimum cut.
  const int n = static_cast<int>(chart.faces.size());
  std::vector<int> side(n);
  for (int f = 0; f < n; ++f)
    side[f] = node[f] == source ? 0 : node[f] == sink ? 1 : color[node[f]] == boost::black_color ? 0 : 1;
  return side;
}

double cut_length(const SweepChart& chart, const std::vector<int>& side) {
  double length = 0.0;
  for (const SweepChart::Interior& e : chart.interior)
    if (side[e.a] != side[e.b]) length += e.length;
  return length;
}

}  // namespace atlas
