#include "seams/visibility/visibility.h"

#include <gtest/gtest.h>

#include <cmath>

#include "seams/compute_seams.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"

namespace visibility {
namespace {

double mean_of(const Eigen::VectorXd& v, const std::vector<bool>& pick) {
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < v.size(); ++i)
    if (pick[i]) sum += v(i), ++n;
  return n ? sum / n : 0.0;
}

TEST(Visibility, PointInsideClosedBoxSeesNothing) {
  const mesh::TriMesh box = mesh::make_cube(3);
  Eigen::MatrixXd points(3, 3), normals(3, 3);
  points << 0, 0, 0, 0.5, -0.3, 0.2, -0.9, 0.9, 0.9;
  normals << 0, 0, 1, 1, 0, 0, 0, 0, 0;
  const Eigen::VectorXd V = point_visibility(box, points, normals, {});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(V(i), 0.0) << "point " << i;
  // The same point outside the box sees every direction but those towards the box.
  Eigen::MatrixXd outside(1, 3), up(1, 3);
  outside << 0, 0, 1.5;
  up << 0, 0, 1;
  EXPECT_GT(point_visibility(box, outside, up, {})(0), 0.5);
}

TEST(Visibility, ConvexSphereIsHalfVisible) {
  const mesh::TriMesh sphere = mesh::make_icosphere(3);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(sphere.F, sphere.num_vertices());
  const EdgeVisibility v = edge_visibility(sphere, topo);
  ASSERT_EQ(v.V.size(), topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) EXPECT_NEAR(v.V(e), 0.5, 0.01) << "edge " << e;
  EXPECT_NEAR(v.V.mean(), 0.5, 0.01);
  // A closed surface casts only the front half of its rays.
  EXPECT_EQ(v.rays, 16LL * sphere.num_vertices());
}

TEST(Visibility, BowlInsideLessVisibleThanOutside) {
  // A bowl with a wall: the outer dome (normals out) and a smaller dome inside it facing the
  // cavity, open below.
  const mesh::TriMesh outer = mesh::make_hemisphere(12, 32);
  mesh::TriMesh inner = outer;
  inner.V *= 0.8;
  inner.F.col(1).swap(inner.F.col(2));
  const mesh::TriMesh bowl = mesh::concatenate(outer, inner);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(bowl.F, bowl.num_vertices());
  const Eigen::VectorXd V = edge_visibility(bowl, topo).V;
  std::vector<bool> is_inner(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) is_inner[e] = topo.EV(e, 0) >= outer.num_vertices();
  std::vector<bool> is_outer(is_inner.size());
  for (size_t e = 0; e < is_inner.size(); ++e) is_outer[e] = !is_inner[e];
  const double inside = mean_of(V, is_inner), outside = mean_of(V, is_outer);
  // The dome's outside: its front half, and behind it a little through the gap's open rim.
  EXPECT_GE(outside, 0.5);
  EXPECT_LT(outside, 0.6);
  EXPECT_LT(inside, 0.6 * outside);
  EXPECT_GT(inside, 0.0);           // the opening shows it
}

TEST(Visibility, ViewSetsFollowTheAxes) {
  const mesh::TriMesh box = mesh::make_cube(4);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(box.F, box.num_vertices());
  auto inside_face = [&](int v, int axis, double side) {  // v inside the cube's face at axis = side
    return box.V(v, axis) == side && (box.V.row(v).cwiseAbs().array() == 1.0).count() == 1;
  };
  auto on_face = [&](int axis, double side) {  // edges between such vertices
    std::vector<bool> pick(topo.num_edges());
    for (int e = 0; e < topo.num_edges(); ++e)
      pick[e] = inside_face(topo.EV(e, 0), axis, side) && inside_face(topo.EV(e, 1), axis, side);
    return pick;
  };
  VisibilityOptions upright;
  upright.views = ViewSet::upright;
  upright.up = Axis::z;
  const Eigen::VectorXd U = edge_visibility(box, topo, upright).V;
  EXPECT_EQ(mean_of(U, on_face(2, 1.0)), 1.0);
  EXPECT_EQ(mean_of(U, on_face(2, -1.0)), 0.0);
  VisibilityOptions front;
  front.views = ViewSet::front;  // up = y: the front is +Z
  const Eigen::VectorXd W = edge_visibility(box, topo, front).V;
  EXPECT_EQ(mean_of(W, on_face(2, 1.0)), 1.0);
  EXPECT_EQ(mean_of(W, on_face(2, -1.0)), 0.0);
  // The top: half of the 60-degree cone looks down on it.
  EXPECT_NEAR(mean_of(W, on_face(1, 1.0)), 0.5, 0.05);
}

TEST(Visibility, ResultsAreDeterministic) {
  const mesh::TriMesh m = mesh::make_spiky_sphere(3);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const Eigen::VectorXd a = edge_visibility(m, topo).V, b = edge_visibility(m, topo).V;
  EXPECT_EQ(a, b);
  EXPECT_GE(a.minCoeff(), 0.0);
  EXPECT_LE(a.maxCoeff(), 0.5);  // closed: nothing seen from behind
  EXPECT_LT(a.minCoeff(), 0.4);  // the horns' roots hide from part of the front half
}

TEST(Visibility, SeamWeightFactors) {
  Eigen::VectorXd V(3);
  V << 0.0, 0.5, 1.0;
  HideOptions o;
  o.gamma = 0.0;
  EXPECT_TRUE(seam_weight_factors(V, o).empty());
  o.gamma = 2.0;
  o.epsilon = 0.05;
  const std::vector<double> f = seam_weight_factors(V, o);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_DOUBLE_EQ(f[0], 0.05 * 0.05);
  EXPECT_DOUBLE_EQ(f[1], 0.55 * 0.55);
  EXPECT_DOUBLE_EQ(f[2], 1.05 * 1.05);
  o.gamma = -1.0;
  EXPECT_THROW(seam_weight_factors(V, o), mesh::InvalidInput);
  VisibilityOptions bad;
  bad.rays = 20;
  const mesh::TriMesh box = mesh::make_cube(1);
  EXPECT_THROW(point_visibility(box, Eigen::MatrixXd::Zero(1, 3), Eigen::MatrixXd::Zero(1, 3), {}, bad),
               mesh::InvalidInput);
}

// A cube whose top face has a deep, narrow groove along y = -0.8 for |x| <= 0.8, beside the
// cube's edge y = -1 of the top face.
mesh::TriMesh grooved_cube() {
  mesh::TriMesh m = mesh::make_cube(20);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (std::abs(m.V(v, 2) - 1) < 1e-12 && std::abs(m.V(v, 1) + 0.8) < 1e-9 && std::abs(m.V(v, 0)) < 0.8 + 1e-9)
      m.V(v, 2) = 0.4;
  return m;
}

int vertex_at(const mesh::TriMesh& m, double x, double y, double z) {
  for (int v = 0; v < m.num_vertices(); ++v)
    if ((m.V.row(v) - Eigen::RowVector3d(x, y, z)).norm() < 1e-9) return v;
  return -1;
}

TEST(HideSeams, DeepCreaseTakesTheHiddenSeam) {
  const mesh::TriMesh m = grooved_cube();
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  // Two terminals, the top corners at y = -1: the seam is the cheapest path between them.
  seams::SeamOptions plain;
  plain.select.c0_threshold = plain.select.c00_threshold = plain.select.cr_threshold = 1e-9;
  plain.extra_terminals = {vertex_at(m, -1, -1, 1), vertex_at(m, 1, -1, 1)};
  ASSERT_GE(plain.extra_terminals[0], 0);
  ASSERT_GE(plain.extra_terminals[1], 0);
  const seams::SeamResult straight = seams::compute_seams(m, topo, plain);
  const Eigen::VectorXd V = edge_visibility(m, topo).V;
  seams::SeamOptions hidden = plain;
  HideOptions hide;
  hide.gamma = 2.0;
  hidden.edge_factor = seam_weight_factors(V, hide);
  const seams::SeamResult routed = seams::compute_seams(m, topo, hidden);
  // The plain seam runs along the cube's edge; the hidden one down the groove.
  double in_groove = 0.0;
  for (int e : routed.edges) {
    const double za = m.V(topo.EV(e, 0), 2), zb = m.V(topo.EV(e, 1), 2);
    if (za < 0.5 && zb < 0.5) in_groove += (m.V.row(topo.EV(e, 0)) - m.V.row(topo.EV(e, 1))).norm();
  }
  EXPECT_NEAR(straight.total_length, 2.0, 1e-9);
  EXPECT_NEAR(in_groove, 1.6, 1e-9);
  EXPECT_LT(routed.total_length, 1.75 * straight.total_length);  // down 0.6 into the groove and up again
  EXPECT_LT(visible_length(m, topo, V, routed.is_seam_edge), 0.5 * visible_length(m, topo, V, straight.is_seam_edge));
  // The same terminals: only the path moved.
  EXPECT_EQ(routed.terminals, straight.terminals);
}

TEST(HideSeams, UnitFactorsGiveThePlainSeams) {
  const mesh::TriMesh m = mesh::make_spiky_sphere(3);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  const seams::SeamResult plain = seams::compute_seams(m, topo);
  seams::SeamOptions ones;
  ones.edge_factor.assign(topo.num_edges(), 1.0);
  const seams::SeamResult same = seams::compute_seams(m, topo, ones);
  EXPECT_EQ(same.edges, plain.edges);
  EXPECT_EQ(same.total_length, plain.total_length);
  ones.edge_factor.pop_back();
  EXPECT_THROW(seams::compute_seams(m, topo, ones), mesh::InvalidInput);
}

}  // namespace
}  // namespace visibility
