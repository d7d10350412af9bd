// Issue 8: the same result at any scale, position, rotation and unit.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "abf/uv_metrics.h"
#include "pipeline/cut_surface.h"
#include "pipeline/prepare.h"
#include "seams/mesh/shapes.h"
#include "texture/io/load_model.h"
#include "tests/support/data.h"

namespace pipeline {
namespace {

struct Outcome {
  std::vector<bool> selected;
  std::vector<bool> seam;               // per edge of the surface topology
  std::vector<double> s1, s2;           // per face of the cut mesh, normalized singular values
  std::vector<double> refined_s1, refined_s2;
};

void singular_values(const mesh::TriMesh& m, const Eigen::MatrixXd& UV, std::vector<double>& s1,
                     std::vector<double>& s2) {
  const double k = abf::uv_metrics(m, UV).uv_scale;
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto d = abf::triangle_distortion(m.V.row(m.F(f, 0)), m.V.row(m.F(f, 1)), m.V.row(m.F(f, 2)),
                                            UV.row(m.F(f, 0)), UV.row(m.F(f, 1)), UV.row(m.F(f, 2)), k);
    s1.push_back(d.s1);
    s2.push_back(d.s2);
  }
}

Outcome run_stages(const mesh::TriMesh& shape, bool refine) {
  io::Model model;
  model.mesh = shape;
  model.source = "generated";
  const PreparedSurface prepared = prepare_surface(model);
  const CutSurface cut = cut_surface(prepared);
  Outcome o;
  o.selected = cut.seams.selection.selected;
  o.seam = cut.seams.is_seam_edge;
  const abf::Flattening flat = abf::flatten(cut.cut.mesh);
  EXPECT_EQ(flat.flipped_triangles, 0);
  for (const auto& w : flat.warnings) ADD_FAILURE() << "flatten: " << w;
  singular_values(cut.cut.mesh, flat.UV, o.s1, o.s2);
  if (refine) {
    abf::RefineOptions options;
    options.threads = 1;  // a fixed summation order
    const abf::RefineResult r = abf::refine_lengths(cut.cut.mesh, flat.UV, options);
    EXPECT_EQ(r.flipped_after, 0);
    singular_values(cut.cut.mesh, r.UV, o.refined_s1, o.refined_s2);
  }
  return o;
}

void expect_same(const Outcome& a, const Outcome& b, double tolerance, const std::string& what) {
  EXPECT_EQ(a.selected, b.selected) << what;
  EXPECT_EQ(a.seam, b.seam) << what;
  ASSERT_EQ(a.s1.size(), b.s1.size()) << what;
  double worst = 0;
  size_t worst_face = 0;
  for (size_t f = 0; f < a.s1.size(); ++f) {
    const double e = std::max(std::abs(a.s1[f] - b.s1[f]) / a.s1[f], std::abs(a.s2[f] - b.s2[f]) / a.s2[f]);
    if (e > worst) {
      worst = e;
      worst_face = f;
    }
  }
  if (worst > tolerance)
    std::cerr << "face " << worst_face << " s " << a.s1[worst_face] << " " << a.s2[worst_face] << " vs " << b.s1[worst_face] << " " << b.s2[worst_face] << "\n";
  EXPECT_LT(worst, tolerance) << what << ": per-triangle distortion after ABF";
  double refined_worst = 0;
  for (size_t f = 0; f < std::min(a.refined_s1.size(), b.refined_s1.size()); ++f) {
    refined_worst = std::max(refined_worst, std::abs(a.refined_s1[f] - b.refined_s1[f]) / a.refined_s1[f]);
    refined_worst = std::max(refined_worst, std::abs(a.refined_s2[f] - b.refined_s2[f]) / a.refined_s2[f]);
  }
  EXPECT_LT(refined_worst, 1e3 * tolerance) << what << ": per-triangle distortion after refinement";
}

mesh::TriMesh transformed(mesh::TriMesh m, double scale, const Eigen::Vector3d& shift, const Eigen::Matrix3d& R) {
  for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) = (scale * (R * m.V.row(v).transpose()) + shift).transpose();
  return m;
}

class Invariance : public ::testing::TestWithParam<int> {};

mesh::TriMesh shape(int which) {
  switch (which) {
    case 0: return mesh::make_spiky_sphere(3);
    case 1: return mesh::make_torus(24, 12);
    default: return mesh::make_hemisphere(10, 24);
  }
}

TEST_P(Invariance, ScaleTranslationRotation) {
  const mesh::TriMesh base = shape(GetParam());
  const Outcome reference = run_stages(base, true);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  expect_same(reference, run_stages(transformed(base, 1e-4, Eigen::Vector3d::Zero(), I), true), 1e-6, "scale 1e-4");
  expect_same(reference, run_stages(transformed(base, 1e4, Eigen::Vector3d::Zero(), I), true), 1e-6, "scale 1e4");
  expect_same(reference, run_stages(transformed(base, 1.0, Eigen::Vector3d::Constant(1e6), I), false), 1e-6,
              "translated by 1e6");
  expect_same(reference, run_stages(transformed(base, 1.0, Eigen::Vector3d::Zero(), R), true), 1e-6, "rotated");
}

INSTANTIATE_TEST_SUITE_P(Shapes, Invariance, ::testing::Values(0, 1, 2));

TEST(InvarianceModels, SharedModelsScaledAndRotated) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(-3, 1, 2).normalized()).toRotationMatrix();
  for (const char* name : {"cat.off", "rabbit.off", "cow.obj", "kitten.off"}) {
    const mesh::TriMesh base = io::load_model(test_support::model_file(name)).mesh;
    const Outcome reference = run_stages(base, false);
    expect_same(reference, run_stages(transformed(base, 1e-4, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()), false),
                1e-6, std::string(name) + " scaled by 1e-4");
    expect_same(reference, run_stages(transformed(base, 1e4, Eigen::Vector3d::Constant(1e6), R), false), 1e-6,
                std::string(name) + " scaled by 1e4, rotated, translated by 1e6");
  }
}

}  // namespace
}  // namespace pipeline
