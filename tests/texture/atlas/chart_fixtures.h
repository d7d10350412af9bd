#pragma once
// Generated charts for the packer's tests and benchmarks (tests/texture/atlas/pack_charts_test.cpp,
// bench/pack_bench.cpp).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <numeric>
#include <vector>

#include "seams/mesh/geometry.h"
#include "seams/mesh/mesh.h"

namespace texture_test {

// A planar grid chart in 3D: nx x ny cells of size h, cells with drop(i, j) removed, placed in
// the plane z = z0 and rotated by a random rotation in 3D. Its input UV is the in-plane
// coordinate (isometric), rotated by `uv_angle` and scaled by `uv_scale` (which the packer must
// normalize away), appended to mesh / UV.
template <class Drop>
inline void append_grid_chart(mesh::TriMesh& mesh, Eigen::MatrixXd& UV, int nx, int ny, double h,
                       double uv_angle, double uv_scale, std::mt19937& rng, Drop drop) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  const Eigen::Vector3d t(10 * U(rng), 10 * U(rng), 10 * U(rng));
  const Eigen::Rotation2Dd ruv(uv_angle);
  const int base = mesh.num_vertices();
  const int nv = (nx + 1) * (ny + 1);
  Eigen::MatrixXd V(base + nv, 3);
  V.topRows(base) = mesh.V;
  Eigen::MatrixXd UV2(base + nv, 2);
  UV2.topRows(base) = UV;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector2d q(i * h, j * h);
      V.row(base + j * (nx + 1) + i) = (R * Eigen::Vector3d(q.x(), q.y(), 0.0) + t).transpose();
      UV2.row(base + j * (nx + 1) + i) = (uv_scale * (ruv * q)).transpose();
    }
  }
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (drop(i, j)) continue;
      const int a = base + j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  }
  Eigen::MatrixXi F(mesh.num_faces() + static_cast<int>(faces.size()), 3);
  F.topRows(mesh.num_faces()) = mesh.F;
  for (size_t k = 0; k < faces.size(); ++k) F.row(mesh.num_faces() + k) = faces[k].transpose();
  // Unused vertices (of dropped cells) are allowed; they keep UV 0.
  mesh.V = V;
  mesh.F = F;
  UV = UV2;
}

// Many random charts: rectangles of random aspect, L shapes, rings (with a hole), diagonal
// strips; random UV rotation and scale.
inline void random_charts(int count, unsigned seed, mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  std::mt19937 rng(seed);
  mesh = mesh::TriMesh();
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  UV.resize(0, 2);
  std::uniform_int_distribution<int> size(1, 12), kind(0, 3);
  std::uniform_real_distribution<double> angle(0.0, 2 * mesh::kPi), logscale(-2.0, 2.0),
      cell(0.05, 0.3);
  for (int c = 0; c < count; ++c) {
    const int nx = size(rng), ny = size(rng), k = kind(rng);
    const double a = angle(rng), s = std::exp(logscale(rng)), h = cell(rng);
    switch (k) {
      case 0:
        append_grid_chart(mesh, UV, nx, ny, h, a, s, rng, [](int, int) { return false; });
        break;
      case 1:  // L shape
        append_grid_chart(mesh, UV, nx + 2, ny + 2, h, a, s, rng,
                          [&](int i, int j) { return i > (nx + 2) / 2 && j > (ny + 2) / 2; });
        break;
      case 2:  // frame with a hole
        append_grid_chart(mesh, UV, nx + 3, ny + 3, h, a, s, rng, [&](int i, int j) {
          return i > 0 && j > 0 && i < nx + 2 && j < ny + 2;
        });
        break;
      default:  // staircase strip
        append_grid_chart(mesh, UV, nx + 4, nx + 4, h, a, s, rng,
                          [&](int i, int j) { return std::abs(i - j) > 1; });
        break;
    }
  }
}

// One triangle (0,0,0), (1,0,0), (0,1,0); ccw in the xy plane.
inline mesh::TriMesh one_triangle() {
  mesh::TriMesh mesh;
  mesh.V.resize(3, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  return mesh;
}

// A strip of `segments` x 2 quads wound `turns` times around the origin in UV (radii 1 to 1.5),
// lifted into a helix in 3D (z grows with the angle, so the surface does not touch itself):
// for turns > 1 the UV layout overlaps itself, and every face is ccw in UV.
inline void spiral_strip(int segments, double turns, mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  const int rings = 3;
  mesh = mesh::TriMesh();
  mesh.V.resize((segments + 1) * rings, 3);
  UV.resize((segments + 1) * rings, 2);
  for (int i = 0; i <= segments; ++i) {
    const double theta = 2 * mesh::kPi * turns * i / segments;
    for (int r = 0; r < rings; ++r) {
      const double radius = 1.0 + 0.25 * r;
      const int v = i * rings + r;
      UV.row(v) << radius * std::cos(theta), radius * std::sin(theta);
      mesh.V.row(v) << UV(v, 0), UV(v, 1), 0.4 * theta;
    }
  }
  mesh.F.resize(2 * segments * (rings - 1), 3);
  int f = 0;
  for (int i = 0; i < segments; ++i) {
    for (int r = 0; r + 1 < rings; ++r) {
      const int a = i * rings + r, b = a + 1, c = a + rings, d = c + 1;  // a->b outwards, a->c ccw
      mesh.F.row(f++) << a, b, d;
      mesh.F.row(f++) << a, d, c;
    }
  }
}

// Every face of mesh, in order: one chart's `faces` argument.
inline std::vector<int> all_faces(const mesh::TriMesh& mesh) {
  std::vector<int> faces(mesh.num_faces());
  std::iota(faces.begin(), faces.end(), 0);
  return faces;
}

}  // namespace texture_test
