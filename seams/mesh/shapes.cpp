#include "seams/mesh/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "seams/mesh/geometry.h"

namespace mesh {
namespace {

// Collects vertices and faces; vertices can be keyed so that shared ones are made once.
struct Builder {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::map<std::array<long long, 3>, int> keyed;

  int add(const Eigen::Vector3d& p) {
    vertices.push_back(p);
    return static_cast<int>(vertices.size()) - 1;
  }
  int add_keyed(const std::array<long long, 3>& key, const Eigen::Vector3d& p) {
    auto [it, inserted] = keyed.try_emplace(key, -1);
    if (inserted) it->second = add(p);
    return it->second;
  }
  void tri(int a, int b, int c) { faces.emplace_back(a, b, c); }
  void quad(int a, int b, int c, int d) {  // a b c d counter-clockwise
    tri(a, b, c);
    tri(a, c, d);
  }
  TriMesh mesh() const {
    TriMesh m;
    m.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
    for (size_t i = 0; i < vertices.size(); ++i) m.V.row(i) = vertices[i];
    m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i) m.F.row(i) = faces[i];
    return m;
  }
};

// Joins consecutive rings of equal size by quads. forward: the quads run along ring i in
// its own direction (a ring going up a cylinder); otherwise against it (rings going away
// from a cap, whose triangles run along the first ring).
void join_rings(Builder& b, const std::vector<std::vector<int>>& rings, bool outward_ccw) {
  for (size_t i = 0; i + 1 < rings.size(); ++i) {
    const auto &r0 = rings[i], &r1 = rings[i + 1];
    const int n = static_cast<int>(r0.size());
    for (int j = 0; j < n; ++j) {
      const int a = r0[j], bb = r0[(j + 1) % n], c = r1[(j + 1) % n], d = r1[j];
      if (outward_ccw) b.quad(a, bb, c, d); else b.quad(a, d, c, bb);
    }
  }
}

// A point fan closing a ring.
void cap(Builder& b, int apex, const std::vector<int>& ring, bool ccw) {
  const int n = static_cast<int>(ring.size());
  for (int j = 0; j < n; ++j) {
    if (ccw) b.tri(apex, ring[j], ring[(j + 1) % n]); else b.tri(apex, ring[(j + 1) % n], ring[j]);
  }
}

std::vector<int> circle(Builder& b, int segments, double radius, double z, double phase = 0.0) {
  std::vector<int> ring;
  for (int j = 0; j < segments; ++j) {
    const double t = 2 * kPi * (j + phase) / segments;
    ring.push_back(b.add({radius * std::cos(t), radius * std::sin(t), z}));
  }
  return ring;
}

}  // namespace

TriMesh make_tetrahedron() {
  Builder b;
  b.add({1, 1, 1});
  b.add({1, -1, -1});
  b.add({-1, 1, -1});
  b.add({-1, -1, 1});
  b.tri(0, 1, 2);
  b.tri(0, 2, 3);
  b.tri(0, 3, 1);
  b.tri(1, 3, 2);
  return b.mesh();
}

TriMesh make_cube(int n) {
  Builder b;
  // Each face: a normal axis, a sign, and two tangent axes ordered so that u x v = normal.
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::vector<std::vector<int>> grid(n + 1, std::vector<int>(n + 1));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          std::array<long long, 3> key{};
          key[axis] = sign > 0 ? n : 0;
          key[u] = i;
          key[v] = j;
          Eigen::Vector3d p;
          for (int d = 0; d < 3; ++d) p(d) = -1.0 + 2.0 * key[d] / n;
          grid[i][j] = b.add_keyed(key, p);
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          if (sign > 0) b.quad(grid[i][j], grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]);
          else b.quad(grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], grid[i + 1][j]);
        }
    }
  return b.mesh();
}

TriMesh make_uv_sphere(int rings, int segments) {
  Builder b;
  const int north = b.add({0, 0, 1});
  std::vector<std::vector<int>> ring_ids;
  for (int i = 1; i < rings; ++i) {
    const double theta = kPi * i / rings;
    ring_ids.push_back(circle(b, segments, std::sin(theta), std::cos(theta)));
  }
  const int south = b.add({0, 0, -1});
  cap(b, north, ring_ids.front(), true);
  join_rings(b, ring_ids, false);
  cap(b, south, ring_ids.back(), false);
  return b.mesh();
}

TriMesh make_icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> V = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : V) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoint.try_emplace(key, -1);
      if (inserted) {
        V.push_back((V[a] + V[b]).normalized());
        it->second = static_cast<int>(V.size()) - 1;
      }
      return it->second;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(4 * F.size());
    for (const auto& f : F) {
      const int ab = mid(f(0), f(1)), bc = mid(f(1), f(2)), ca = mid(f(2), f(0));
      next.emplace_back(f(0), ab, ca);
      next.emplace_back(f(1), bc, ab);
      next.emplace_back(f(2), ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    F = std::move(next);
  }
  Builder b;
  b.vertices = V;
  b.faces = F;
  return b.mesh();
}

TriMesh make_torus(int rings, int segments, double R, double r) {
  Builder b;
  std::vector<std::vector<int>> grid(rings, std::vector<int>(segments));
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double u = 2 * kPi * i / rings, v = 2 * kPi * j / segments;
      grid[i][j] = b.add({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j)
      b.quad(grid[i][j], grid[(i + 1) % rings][j], grid[(i + 1) % rings][(j + 1) % segments],
             grid[i][(j + 1) % segments]);
  return b.mesh();
}

namespace {
// A planar square [-1, 1] x [-h, h] grid with `holes` square holes in a row; cells of size 2/n.
struct Plate {
  std::vector<std::vector<int>> ids;
  std::vector<std::vector<bool>> cell_kept;
};
Plate plate_grid(Builder& b, int n, int holes, double z, double half_height, long long layer) {
  const int nx = n * std::max(1, holes), ny = n;
  Plate p;
  p.cell_kept.assign(nx, std::vector<bool>(ny, true));
  for (int h = 0; h < holes; ++h)  // each hole: the middle third of its n x n block
    for (int i = h * n + n / 3; i < h * n + n - n / 3; ++i)
      for (int j = n / 3; j < n - n / 3; ++j) p.cell_kept[i][j] = false;
  p.ids.assign(nx + 1, std::vector<int>(ny + 1, -1));
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      p.ids[i][j] = b.add_keyed({i, j, layer}, {-1.0 * std::max(1, holes) + 2.0 * i / n, -half_height + 2.0 * half_height * j / ny, z});
  return p;
}
}  // namespace

TriMesh make_disk(int rings, int segments, int holes) {
  Builder b;
  if (holes <= 0) {
    const int center = b.add({0, 0, 0});
    std::vector<std::vector<int>> ring_ids;
    for (int i = 1; i <= rings; ++i) ring_ids.push_back(circle(b, segments, static_cast<double>(i) / rings, 0.0, 0.5 * (i % 2)));
    cap(b, center, ring_ids.front(), true);
    join_rings(b, ring_ids, false);
    return b.mesh();
  }
  const int n = std::max(3, rings);
  Plate p = plate_grid(b, n, holes, 0.0, 1.0, 0);
  for (size_t i = 0; i < p.cell_kept.size(); ++i)
    for (size_t j = 0; j < p.cell_kept[i].size(); ++j)
      if (p.cell_kept[i][j]) b.quad(p.ids[i][j], p.ids[i + 1][j], p.ids[i + 1][j + 1], p.ids[i][j + 1]);
  TriMesh m = b.mesh();
  // Drop vertices inside holes that no face uses.
  std::vector<int> all(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) all[f] = f;
  return submesh(m, all);
}

TriMesh make_multi_torus(int genus, int resolution) {
  // The double of a plate with `genus` holes: top and bottom copies glued by walls along
  // every boundary loop is a closed surface of that genus.
  Builder b;
  const int n = std::max(3, resolution / 2);
  const double thickness = 0.25;
  Plate top = plate_grid(b, n, genus, thickness, 1.0, 0);
  Plate bottom = plate_grid(b, n, genus, -thickness, 1.0, 1);
  const int nx = static_cast<int>(top.cell_kept.size()), ny = static_cast<int>(top.cell_kept[0].size());
  const auto kept = [&](int i, int j) { return i >= 0 && j >= 0 && i < nx && j < ny && top.cell_kept[i][j]; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (!kept(i, j)) continue;
      b.quad(top.ids[i][j], top.ids[i + 1][j], top.ids[i + 1][j + 1], top.ids[i][j + 1]);
      b.quad(bottom.ids[i][j], bottom.ids[i][j + 1], bottom.ids[i + 1][j + 1], bottom.ids[i + 1][j]);
      // Walls on the cell sides that border removed or outside cells, facing outward.
      if (!kept(i, j - 1)) b.quad(top.ids[i][j], bottom.ids[i][j], bottom.ids[i + 1][j], top.ids[i + 1][j]);
      if (!kept(i + 1, j)) b.quad(top.ids[i + 1][j], bottom.ids[i + 1][j], bottom.ids[i + 1][j + 1], top.ids[i + 1][j + 1]);
      if (!kept(i, j + 1)) b.quad(top.ids[i + 1][j + 1], bottom.ids[i + 1][j + 1], bottom.ids[i][j + 1], top.ids[i][j + 1]);
      if (!kept(i - 1, j)) b.quad(top.ids[i][j + 1], bottom.ids[i][j + 1], bottom.ids[i][j], top.ids[i][j]);
    }
  TriMesh m = b.mesh();
  std::vector<int> all(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) all[f] = f;
  return submesh(m, all);
}

TriMesh make_grid(int nx, int ny, double bump_amplitude, int bump_frequency) {
  Builder b;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = static_cast<double>(i) / nx, y = static_cast<double>(j) / ny;
      b.add({x, y, bump_amplitude * std::sin(2 * kPi * bump_frequency * x) * std::sin(2 * kPi * bump_frequency * y)});
    }
  const auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) b.quad(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return b.mesh();
}

TriMesh make_open_cylinder(int rings, int segments, double height) {
  Builder b;
  std::vector<std::vector<int>> ring_ids;
  for (int i = 0; i <= rings; ++i) ring_ids.push_back(circle(b, segments, 1.0, height * i / rings - height / 2));
  join_rings(b, ring_ids, true);
  return b.mesh();
}

TriMesh make_open_cone(int rings, int segments, double height) {
  Builder b;
  const int apex = b.add({0, 0, height});
  std::vector<std::vector<int>> ring_ids;
  for (int i = 1; i <= rings; ++i) {
    const double s = static_cast<double>(i) / rings;
    ring_ids.push_back(circle(b, segments, s, height * (1 - s)));
  }
  cap(b, apex, ring_ids.front(), true);
  join_rings(b, ring_ids, false);
  return b.mesh();
}

TriMesh make_hemisphere(int rings, int segments) {
  Builder b;
  const int pole = b.add({0, 0, 1});
  std::vector<std::vector<int>> ring_ids;
  for (int i = 1; i <= rings; ++i) {
    const double theta = 0.5 * kPi * i / rings;
    ring_ids.push_back(circle(b, segments, std::sin(theta), std::cos(theta)));
  }
  cap(b, pole, ring_ids.front(), true);
  join_rings(b, ring_ids, false);
  return b.mesh();
}

TriMesh make_spiky_sphere(int subdivisions) {
  TriMesh m = make_icosphere(subdivisions);
  // Horns along six of the icosahedron's vertex directions, so each tip is a mesh vertex.
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const Eigen::Vector3d axes[6] = {{1, t, 0}, {-1, -t, 0}, {0, 1, t}, {0, -1, -t}, {t, 0, 1}, {-t, 0, -1}};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose();
    double r = 1.0;
    for (const auto& a : axes) {  // a cone-like horn: height falls off linearly-squared with the angle
      const double angle = std::acos(std::clamp(p.dot(a.normalized()), -1.0, 1.0));
      r += 1.2 * std::pow(std::max(0.0, 1.0 - angle / 0.45), 2.0);
    }
    m.V.row(v) = r * p.transpose();
  }
  return m;
}

TriMesh make_bumpy_sphere(int faces, double amplitude, int frequency) {
  const int rings = std::max(3, static_cast<int>(std::lround(std::sqrt(faces / 2.0))));
  TriMesh m = make_uv_sphere(rings, rings + 1);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose();
    const double theta = std::acos(std::clamp(p.z(), -1.0, 1.0)), phi = std::atan2(p.y(), p.x());
    m.V.row(v) = (1.0 + amplitude * std::sin(frequency * theta) * std::sin(frequency * phi)) * p.transpose();
  }
  return m;
}

TriMesh concatenate(const TriMesh& a, const TriMesh& b) {
  TriMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

}  // namespace mesh
