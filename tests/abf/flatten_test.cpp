#include "abf/flatten.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "abf/lscm.h"
#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/repair.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"
#include "tests/support/data.h"

namespace {

using mesh::kPi;

// Mean and max |UV angle - 3D angle| over all corners (radians), as tools/uveval measures.
struct AngleError {
  double mean = 0.0, max = 0.0;
};
AngleError angle_error(const mesh::TriMesh& m, const Eigen::MatrixXd& UV) {
  const Eigen::VectorXd a3 = mesh::corner_angles(m);
  AngleError e;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const double a2 = mesh::angle_at_2d(UV.row(m.F(f, k)).transpose(), UV.row(m.F(f, (k + 1) % 3)).transpose(),
                                           UV.row(m.F(f, (k + 2) % 3)).transpose());
      const double d = std::abs(a2 - a3(3 * f + k));
      e.mean += d;
      e.max = std::max(e.max, d);
    }
  e.mean /= 3.0 * m.num_faces();
  return e;
}

int flipped(const mesh::TriMesh& m, const Eigen::MatrixXd& UV) {
  int n = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    if (mesh::signed_area_2d(UV.row(m.F(f, 0)).transpose(), UV.row(m.F(f, 1)).transpose(),
                              UV.row(m.F(f, 2)).transpose()) <= 0.0)
      ++n;
  return n;
}

// Cuts along the edges whose endpoints both lie on the half-plane y = 0, x >= 0 (a
// generator of the cylinder / cone shapes, whose rings start at angle 0).
mesh::TriMesh cut_along_generator(const mesh::TriMesh& m) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  auto on_line = [&](int v) { return std::abs(m.V(v, 1)) < 1e-12 && m.V(v, 0) > -1e-12; };
  std::vector<bool> seam(topo.num_edges(), false);
  int count = 0;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (!topo.is_boundary_edge(e) && on_line(topo.EV(e, 0)) && on_line(topo.EV(e, 1))) seam[e] = true, ++count;
  EXPECT_GT(count, 0);
  return seams::cut_mesh(m, topo, seam).mesh;
}

TEST(Flatten, FlatDiskIsIsometric) {
  mesh::TriMesh disk = mesh::make_disk(10, 30);
  disk.V *= 37.0;  // units must not matter
  const abf::Flattening r = abf::flatten(disk);
  EXPECT_EQ(r.method_used, abf::Method::abf);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_LT(angle_error(disk, r.UV).max, 1e-8);
  EXPECT_LT((r.corner_angles - mesh::corner_angles(disk)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(r.flipped_triangles, 0);
  // Isometric scale: UV area equals 3D area.
  double uv_area = 0.0;
  for (int f = 0; f < disk.num_faces(); ++f)
    uv_area += mesh::signed_area_2d(r.UV.row(disk.F(f, 0)).transpose(), r.UV.row(disk.F(f, 1)).transpose(),
                                     r.UV.row(disk.F(f, 2)).transpose());
  EXPECT_NEAR(uv_area / mesh::face_areas(disk).sum(), 1.0, 1e-10);
}

TEST(Flatten, CutCylinderAndConeAreDevelopedWithoutDistortion) {
  // Flat-faced approximations of developable surfaces: discrete angle sums are 2 pi at
  // every interior vertex already, so the flattening keeps the angles.
  for (const mesh::TriMesh& shape : {mesh::make_open_cylinder(6, 32), mesh::make_open_cone(8, 32)}) {
    const mesh::TriMesh cut = cut_along_generator(shape);
    const abf::Flattening r = abf::flatten(cut);
    ASSERT_EQ(r.method_used, abf::Method::abf) << (r.warnings.empty() ? "" : r.warnings[0]);
    EXPECT_EQ(r.components, 1);
    EXPECT_LT(angle_error(cut, r.UV).max, 1e-6);
    EXPECT_EQ(r.flipped_triangles, 0);
    EXPECT_EQ(flipped(cut, r.UV), 0);
    ASSERT_EQ(r.residual_history.size(), 1u);
    EXPECT_LT(r.residual_history[0].back(), 1e-10);
  }
}

TEST(Flatten, AbfBeatsLscmOnCurvedDisks) {
  for (const mesh::TriMesh& m : {mesh::make_hemisphere(20, 60), mesh::make_grid(40, 40, 0.2, 3)}) {
    const abf::Flattening a = abf::flatten(m);
    const abf::Flattening l = abf::lscm(m);
    ASSERT_EQ(a.method_used, abf::Method::abf);
    EXPECT_EQ(flipped(m, a.UV), 0);
    EXPECT_EQ(a.flipped_triangles, 0);
    const double ea = angle_error(m, a.UV).mean, el = angle_error(m, l.UV).mean;
    EXPECT_LT(ea, el);
    EXPECT_GT(ea, 0.0);
    // The layout reproduces the solved angles (they are those of a planar triangulation).
    EXPECT_LT(std::abs(angle_error(m, a.UV).mean - ((a.corner_angles - mesh::corner_angles(m)).cwiseAbs().mean())),
              1e-8);
  }
}

TEST(Flatten, ChartCacheReusesOnlyUnchangedCharts) {
  const mesh::TriMesh m = mesh::concatenate(mesh::concatenate(mesh::make_hemisphere(8, 24), mesh::make_disk(4, 12)),
                                              mesh::make_grid(6, 6, 0.2));
  abf::ChartCache cache;
  const abf::Flattening first = abf::flatten(m, {}, &cache);
  ASSERT_EQ(first.components, 3);
  EXPECT_EQ(first.reused_charts, 0);
  ASSERT_EQ(cache.charts.size(), 3u);

  const abf::Flattening again = abf::flatten(m, {}, &cache);
  EXPECT_EQ(again.reused_charts, 3);
  EXPECT_EQ(again.UV, first.UV);
  EXPECT_EQ(again.corner_angles, first.corner_angles);
  EXPECT_EQ(again.iterations, first.iterations);
  EXPECT_EQ(again.vertex_rank, first.vertex_rank);
  EXPECT_EQ(again.seconds_solve, 0.0);

  // Moving one vertex of the last component (the grid) changes that chart only.
  mesh::TriMesh moved = m;
  moved.V(moved.num_vertices() - 1, 2) += 0.05;
  const abf::Flattening changed = abf::flatten(moved, {}, &cache);
  EXPECT_EQ(changed.reused_charts, 2);
  const abf::Flattening fresh = abf::flatten(moved);
  EXPECT_EQ(changed.UV, fresh.UV);
  EXPECT_EQ(changed.corner_angles, fresh.corner_angles);
}

TEST(Flatten, ComponentsAreScaledSeparatelyAndPlacedApart) {
  mesh::TriMesh big = mesh::make_hemisphere(8, 24);
  big.V *= 3.0;
  const mesh::TriMesh m = mesh::concatenate(mesh::concatenate(big, mesh::make_disk(4, 12)), mesh::make_grid(5, 5, 0.2));
  const abf::Flattening r = abf::flatten(m);
  ASSERT_EQ(r.components, 3);
  ASSERT_EQ(r.face_component.size(), m.num_faces());
  const Eigen::VectorXd areas = mesh::face_areas(m);
  std::vector<Eigen::AlignedBox2d> boxes(3);
  std::vector<double> uv(3, 0.0), a3(3, 0.0);
  for (int f = 0; f < m.num_faces(); ++f) {
    const int c = r.face_component(f);
    for (int k = 0; k < 3; ++k) boxes[c].extend(r.UV.row(m.F(f, k)).transpose());
    uv[c] += mesh::signed_area_2d(r.UV.row(m.F(f, 0)).transpose(), r.UV.row(m.F(f, 1)).transpose(),
                                   r.UV.row(m.F(f, 2)).transpose());
    a3[c] += areas(f);
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(uv[c] / a3[c], 1.0, 1e-9);
    for (int d = c + 1; d < 3; ++d) EXPECT_FALSE(boxes[c].intersects(boxes[d])) << c << " " << d;
  }
  EXPECT_EQ(r.iterations.size(), 3u);
  EXPECT_EQ(r.component_method, std::vector<abf::Method>(3, abf::Method::abf));
}

TEST(Flatten, ScaleInvariant) {
  const mesh::TriMesh m = mesh::make_hemisphere(8, 24);
  mesh::TriMesh scaled = m;
  scaled.V *= 1e-4;
  const abf::Flattening a = abf::flatten(m), b = abf::flatten(scaled);
  EXPECT_LT((a.UV * 1e-4 - b.UV).cwiseAbs().maxCoeff(), 1e-10 * 1e-4 * a.UV.cwiseAbs().maxCoeff());
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(Flatten, NonConvergenceKeepsTheLayoutWithFewerFlipsAndWarns) {
  const mesh::TriMesh m = mesh::make_hemisphere(10, 30);
  abf::AbfOptions options;
  options.max_iterations = 1;
  const abf::Flattening r = abf::flatten(m, options);
  const abf::Flattening fallback = abf::lscm(m);
  ASSERT_EQ(r.warnings.size(), 2u);  // never silent: what failed, and what was kept
  EXPECT_NE(r.warnings[0].find("did not converge"), std::string::npos);
  EXPECT_EQ(r.residual_history[0].size(), 2u);  // the failed attempt is kept
  EXPECT_LE(r.flipped_triangles, fallback.flipped_triangles);
  if (r.method_used == abf::Method::lscm) {
    EXPECT_NE(r.warnings[1].find("used LSCM"), std::string::npos);
    EXPECT_LT((r.UV - fallback.UV).cwiseAbs().maxCoeff(), 1e-12);
  } else {
    EXPECT_NE(r.warnings[1].find("kept the unconverged ABF++ layout"), std::string::npos);
  }
}

TEST(Flatten, ReusedFactorizationGivesTheSameResult) {
  const mesh::TriMesh m = mesh::make_grid(30, 30, 0.25, 2);
  abf::AbfOptions strict;
  strict.reuse_factorization = false;
  const abf::Flattening a = abf::flatten(m), b = abf::flatten(m, strict);
  EXPECT_LT((a.corner_angles - b.corner_angles).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.UV - b.UV).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Flatten, ChartWithoutInteriorVertices) {
  mesh::TriMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 2, 0, 0, 2, 1, 0.5, 0, 1, 0, 1, 0, 0;  // vertex 4 splits edge 0-1 (a straight boundary angle)
  m.F.resize(3, 3);
  m.F << 4, 1, 2, 0, 4, 2, 0, 2, 3;
  const abf::Flattening r = abf::flatten(m);
  EXPECT_EQ(r.method_used, abf::Method::abf);
  EXPECT_TRUE(r.UV.allFinite());
  EXPECT_TRUE(r.corner_angles.allFinite());
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_LT(angle_error(m, r.UV).max, 1e-8);  // no interior vertex: the 3D angles are flat already
  EXPECT_EQ(r.iterations[0], 0);
}

TEST(Flatten, RejectsInputThatIsNotDisks) {
  EXPECT_THROW(abf::flatten(mesh::make_icosphere(2)), mesh::InvalidInput);            // closed
  EXPECT_THROW(abf::flatten(mesh::make_open_cylinder(3, 12)), mesh::InvalidInput);    // annulus
  EXPECT_THROW(abf::flatten(mesh::make_disk(4, 4, 1)), mesh::InvalidInput);           // hole
  EXPECT_THROW(abf::flatten(mesh::TriMesh{}), mesh::InvalidInput);                    // empty
  mesh::TriMesh bad = mesh::make_disk(3, 8);
  bad.F(2, 1) = 1000;
  EXPECT_THROW(abf::flatten(bad), mesh::InvalidInput);
  mesh::TriMesh nan = mesh::make_disk(3, 8);
  nan.V(3, 0) = std::nan("");
  EXPECT_THROW(abf::flatten(nan), mesh::InvalidInput);
}

// Minimal OFF reader for the shared models (the abf tests link no I/O module):
// OFF / NOFF / COFF headers, extra per-vertex values ignored, polygons fan-triangulated.
bool read_off(const std::filesystem::path& file, mesh::TriMesh& mesh) {
  std::ifstream in(file);
  std::string line;
  auto next_line = [&](std::istringstream& ls) {
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
      ls = std::istringstream(line);
      return true;
    }
    return false;
  };
  std::istringstream ls;
  std::string header;
  if (!next_line(ls) || !(ls >> header) || header.find("OFF") == std::string::npos) return false;
  int nv = 0, nf = 0;
  if (!(ls >> nv >> nf) && !(next_line(ls) && ls >> nv >> nf)) return false;
  mesh.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v)
    if (!next_line(ls) || !(ls >> mesh.V(v, 0) >> mesh.V(v, 1) >> mesh.V(v, 2))) return false;
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < nf; ++f) {
    int n = 0;
    if (!next_line(ls) || !(ls >> n)) return false;
    std::vector<int> idx(n);
    for (int& i : idx) ls >> i;
    for (int k = 1; k + 1 < n; ++k) faces.emplace_back(idx[0], idx[k], idx[k + 1]);
  }
  mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) mesh.F.row(f) = faces[f].transpose();
  return true;
}

TEST(Flatten, SharedModelsCutBySeamsHaveNoFlipsAndBeatLscm) {
  int models = 0;
  for (const std::filesystem::path& file : test_support::data_files("models", {".off"}, false)) {
    const std::string name = file.filename().string();
    mesh::TriMesh raw;
    ASSERT_TRUE(read_off(file, raw)) << file;
    const mesh::TriMesh mesh = mesh::repair(raw).mesh;
    const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
    const seams::SeamResult seams_result = seams::compute_seams(mesh, topo);
    const mesh::TriMesh cut = seams::cut_mesh(mesh, topo, seams_result.is_seam_edge).mesh;
    const abf::Flattening a = abf::flatten(cut);
    const abf::Flattening l = abf::lscm(cut);
    EXPECT_EQ(a.method_used, abf::Method::abf) << name << ": " << (a.warnings.empty() ? "" : a.warnings[0]);
    EXPECT_EQ(a.flipped_triangles, 0) << name;
    EXPECT_LT(angle_error(cut, a.UV).mean, angle_error(cut, l.UV).mean) << name;
    EXPECT_TRUE(a.UV.allFinite()) << name;
    ++models;
    std::printf("[ model    ] %-14s %6d faces, %3d charts, ABF %2d steps, mean angle error ABF %.4f deg, LSCM %.4f deg\n",
                name.c_str(), cut.num_faces(), a.components, *std::max_element(a.iterations.begin(), a.iterations.end()),
                angle_error(cut, a.UV).mean * 180 / kPi, angle_error(cut, l.UV).mean * 180 / kPi);
  }
  EXPECT_GT(models, 0);
}

}  // namespace
