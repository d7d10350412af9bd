#include "seams/mesh/weld.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>

#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/geometry.h"

namespace mesh {
namespace {

using Cell = std::array<long long, 3>;

// The vertices some face uses, in increasing order.
std::vector<int> used_vertices(const TriMesh& mesh, std::vector<bool>& used) {
  used.assign(mesh.num_vertices(), false);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) used[mesh.F(f, k)] = true;
  std::vector<int> vertices;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[v]) vertices.push_back(v);
  return vertices;
}

// Cells of the tolerance's size, measured from the bounding box corner so that a model
// far from the origin welds exactly as one at the origin; sorted.
std::vector<std::pair<Cell, int>> sorted_cells(const TriMesh& mesh, const std::vector<int>& vertices, double tolerance) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(0.0);
  if (!vertices.empty()) {
    lo = mesh.V.row(vertices[0]).transpose();
    for (int v : vertices) lo = lo.cwiseMin(mesh.V.row(v).transpose());
  }
  const double cell_size = tolerance > 0 ? tolerance : 1.0;
  std::vector<std::pair<Cell, int>> cells;
  cells.reserve(vertices.size());
  for (int v : vertices) {
    Cell c{};
    for (int d = 0; d < 3; ++d)
      c[d] = tolerance > 0 ? static_cast<long long>(std::floor((mesh.V(v, d) - lo(d)) / cell_size)) : 0;
    cells.push_back({c, v});
  }
  std::sort(cells.begin(), cells.end());
  return cells;
}

// Unites the vertices within `tolerance` of each other (in the same or adjacent cells).
void unite_near(const TriMesh& mesh, const std::vector<std::pair<Cell, int>>& cells, double tolerance,
                DisjointSets& sets) {
  const double tolerance2 = tolerance * tolerance;
  for (const auto& [cell, v] : cells) {
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const Cell key{cell[0] + dx, cell[1] + dy, cell[2] + dz};
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(key, -1));
          for (; it != cells.end() && it->first == key; ++it)
            if (it->second < v && (mesh.V.row(it->second) - mesh.V.row(v)).squaredNorm() <= tolerance2)
              sets.unite(it->second, v);
        }
  }
}

// Exact welding: the key is the position itself.
void unite_equal(const TriMesh& mesh, std::vector<int> vertices, DisjointSets& sets) {
  std::sort(vertices.begin(), vertices.end(), [&](int a, int b) {
    return std::tie(mesh.V(a, 0), mesh.V(a, 1), mesh.V(a, 2), a) <
           std::tie(mesh.V(b, 0), mesh.V(b, 1), mesh.V(b, 2), b);
  });
  for (size_t i = 1; i < vertices.size(); ++i)
    if (mesh.V.row(vertices[i]) == mesh.V.row(vertices[i - 1])) sets.unite(vertices[i], vertices[i - 1]);
}

// result.to_welded; returns the welded vertices' representatives.
std::vector<int> number_welded(const std::vector<bool>& used, DisjointSets& sets, WeldResult& result) {
  const int nv = static_cast<int>(used.size());
  result.to_welded = Eigen::VectorXi::Constant(nv, -1);
  std::vector<int> representatives;
  std::vector<int> welded_of_root(nv, -1);
  for (int v = 0; v < nv; ++v) {  // increasing order: each set is represented by its lowest vertex
    if (!used[v]) continue;
    int& w = welded_of_root[sets.find(v)];
    if (w < 0) {
      w = static_cast<int>(representatives.size());
      representatives.push_back(v);
    }
    result.to_welded(v) = w;
  }
  return representatives;
}

void welded_mesh(const TriMesh& mesh, const std::vector<int>& representatives, WeldResult& result) {
  const int nw = static_cast<int>(representatives.size());
  result.mesh.V.resize(nw, 3);
  result.to_original.resize(nw);
  for (int w = 0; w < nw; ++w) {
    result.mesh.V.row(w) = mesh.V.row(representatives[w]);
    result.to_original(w) = representatives[w];
  }
  result.mesh.F.resize(mesh.num_faces(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) result.mesh.F(f, k) = result.to_welded(mesh.F(f, k));
  result.mesh.face_primitive = mesh.face_primitive;
}

}  // namespace

WeldResult weld(const TriMesh& mesh, const WeldOptions& options) {
  const int nv = mesh.num_vertices();
  std::vector<bool> used;
  const std::vector<int> vertices = used_vertices(mesh, used);
  const double tolerance = options.relative_tolerance * bounding_box_diagonal(mesh);
  DisjointSets sets(nv);
  if (tolerance > 0) unite_near(mesh, sorted_cells(mesh, vertices, tolerance), tolerance, sets);
  else unite_equal(mesh, vertices, sets);

  WeldResult result;
  const std::vector<int> representatives = number_welded(used, sets, result);
  welded_mesh(mesh, representatives, result);
  const int nw = static_cast<int>(representatives.size());
  result.merged_vertices = static_cast<int>(vertices.size()) - nw;
  result.unreferenced_vertices = nv - static_cast<int>(vertices.size());
  return result;
}

}  // namespace mesh
