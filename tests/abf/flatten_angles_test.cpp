#include "abf/flatten_angles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "abf/lscm.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"

namespace {

using mesh::kPi;

struct Residuals {
  double triangle = 0.0, vertex = 0.0, wheel = 0.0;
};

// Constraint residuals recomputed independently: sums per face and per interior vertex,
// and the sine-law product around every interior vertex (product form, not logs).
Residuals residuals(const mesh::TriMesh& mesh, const Eigen::VectorXd& alpha) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  Residuals r;
  for (int f = 0; f < mesh.num_faces(); ++f)
    r.triangle = std::max(r.triangle, std::abs(alpha.segment<3>(3 * f).sum() - kPi));
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (topo.boundary_vertex[v] || topo.vertex_corner(v) < 0) continue;
    double sum = 0.0, up = 1.0, down = 1.0;
    for (int c : mesh::one_ring_corners(topo, v)) {
      sum += alpha(c);
      up *= std::sin(alpha(mesh::next_corner(c)));
      down *= std::sin(alpha(mesh::prev_corner(c)));
    }
    r.vertex = std::max(r.vertex, std::abs(sum - 2 * kPi));
    r.wheel = std::max(r.wheel, std::abs(up / down - 1.0));
  }
  return r;
}

abf::AnglesResult solve(const mesh::TriMesh& mesh, const abf::AbfOptions& options = {}) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  return abf::flatten_angles(mesh, topo, options);
}

TEST(FlattenAngles, FlatDiskKeepsItsAngles) {
  const mesh::TriMesh disk = mesh::make_disk(8, 24);
  const abf::AnglesResult r = solve(disk);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations, 0);  // feasible at the targets: nothing to do
  EXPECT_LT((r.corner_angles - mesh::corner_angles(disk)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(r.energy, 1e-20);
}

TEST(FlattenAngles, HemisphereSatisfiesEveryConstraint) {
  const mesh::TriMesh mesh = mesh::make_hemisphere(16, 48);
  const abf::AnglesResult r = solve(mesh);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_LT(r.residual, 1e-10);
  EXPECT_EQ(r.residual_history.size(), static_cast<size_t>(r.iterations + 1));
  EXPECT_GT(r.residual_history.front(), 1e-3);  // the 3D angles are not flat
  const Residuals res = residuals(mesh, r.corner_angles);
  EXPECT_LT(res.triangle, 1e-10 * kPi);
  EXPECT_LT(res.vertex, 1e-10 * 2 * kPi);
  EXPECT_LT(res.wheel, 1e-9);
  EXPECT_GT(r.corner_angles.minCoeff(), 0.0);
  EXPECT_EQ(r.clamped_angles, 0);
  EXPECT_TRUE(r.corner_angles.allFinite());
}

TEST(FlattenAngles, StronglyCurvedChartsConvergeInFewNewtonSteps) {
  // Bumpy grids whose wheel multipliers make some corners' Lagrangian Hessian negative: with
  // each face's Hessian kept exact on its triangle plane, Newton converges quadratically
  // (5 and 6 steps; 9 and 11 with the negative terms clamped per corner). The steeper grid
  // needs its multipliers solved as a change from the previous ones: solved whole, the
  // constraint residual stalled near 2e-9 for 18 steps (32 in all, 14 now).
  struct Case {
    int n;
    double amplitude;
    int max_steps;
  };
  for (const Case c : {Case{16, 0.20, 6}, Case{16, 0.25, 7}, Case{30, 0.40, 16}}) {
    const abf::AnglesResult r = solve(mesh::make_grid(c.n, c.n, c.amplitude, 3));
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_LE(r.iterations, c.max_steps) << c.n << " " << c.amplitude;
    EXPECT_LT(r.residual, 1e-10);
    EXPECT_LT(r.last_step, 1e-8);
  }
}

TEST(FlattenAngles, EnergyBelowThatOfAnotherFlatTriangulation) {
  // The angles of LSCM's layout are feasible too (a planar triangulation), so the ABF
  // minimizer's energy against the same targets cannot be larger.
  for (const mesh::TriMesh& mesh : {mesh::make_hemisphere(10, 32), mesh::make_grid(20, 20, 0.15, 2)}) {
    const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
    const abf::AnglesResult r = abf::flatten_angles(mesh, topo);
    ASSERT_TRUE(r.converged) << r.failure;
    const abf::Layout l = abf::lscm(mesh, topo);
    double lscm_energy = 0.0;
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const double a = mesh::angle_at_2d(l.UV.row(mesh.F(f, k)).transpose(), l.UV.row(mesh.F(f, (k + 1) % 3)).transpose(),
                                            l.UV.row(mesh.F(f, (k + 2) % 3)).transpose());
        const double b = r.target_angles(3 * f + k);
        lscm_energy += (a - b) * (a - b) / (b * b);
      }
    EXPECT_LT(r.energy, lscm_energy);
    EXPECT_GT(r.energy, 0.0);
  }
}

TEST(FlattenAngles, IterationCapIsReportedNotThrown) {
  abf::AbfOptions options;
  options.max_iterations = 1;
  const abf::AnglesResult r = solve(mesh::make_hemisphere(10, 32), options);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_FALSE(r.failure.empty());
  EXPECT_TRUE(r.corner_angles.allFinite());
}

TEST(FlattenAngles, UnconvergedSolveReturnsItsMostFeasibleIterate) {
  // A steep bumpy grid without seams: full Newton steps wander (residual 0.3 at the targets,
  // then between 2 and 9), so the targets themselves are the most feasible iterate.
  const abf::AnglesResult r = solve(mesh::make_grid(30, 30, 0.5, 3));
  ASSERT_FALSE(r.converged);
  const double best = *std::min_element(r.residual_history.begin(), r.residual_history.end());
  EXPECT_LT(best, r.residual_history.back());
  EXPECT_EQ(r.residual, best);
  EXPECT_NE(r.failure.find("kept step"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.corner_angles.allFinite());
  EXPECT_EQ(static_cast<int>(r.residual_history.size()), r.iterations + 1);
}

TEST(FlattenAngles, ProgressIsReportedAndCanCancel) {
  int calls = 0;
  abf::AbfOptions options;
  options.progress = [&](double fraction) {
    EXPECT_GE(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
    return ++calls < 2;
  };
  EXPECT_THROW(solve(mesh::make_hemisphere(10, 32), options), mesh::SolverFailure);
  EXPECT_EQ(calls, 2);
}

TEST(FlattenAngles, StatusSaysHowTheSolveEnded) {
  const abf::AnglesResult converged = solve(mesh::make_hemisphere(10, 32));
  EXPECT_EQ(converged.status, abf::AnglesStatus::converged);
  EXPECT_TRUE(converged.failure.empty());

  abf::AbfOptions options;
  options.max_iterations = 1;
  const abf::AnglesResult capped = solve(mesh::make_hemisphere(10, 32), options);
  EXPECT_EQ(capped.status, abf::AnglesStatus::iteration_cap);
  EXPECT_EQ(capped.failure.rfind("iteration cap 1 reached, residual ", 0), 0u) << capped.failure;
  // Reaching the cap is not redone with the clamped Hessian: no steps are discarded.
  EXPECT_EQ(capped.discarded_steps, 0);
  EXPECT_EQ(capped.iterations, 1);
}

TEST(FlattenAngles, StatusNames) {
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::converged), "converged");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::iteration_cap), "iteration cap");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::wandered), "residual rose twice");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::solver_failure), "solver failure");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::non_finite_residual), "non-finite constraint residual");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::non_finite_step), "non-finite Newton step");
  EXPECT_EQ(abf::to_string(abf::AnglesStatus::non_finite_angles), "non-finite angles");
}

TEST(FlattenAngles, MethodNames) {
  EXPECT_EQ(abf::to_string(abf::Method::abf), "abf");
  EXPECT_EQ(abf::to_string(abf::Method::lscm), "lscm");
}

}  // namespace
