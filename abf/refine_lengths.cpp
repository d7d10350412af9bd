#include "abf/refine_lengths.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "abf/boundary_overlap.h"
#include "abf/refine_energy.h"
#include "abf/refine_parts.h"
#include "abf/sparse_cholesky.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"
#include "seams/mesh/topology.h"

namespace abf {
namespace {

using Clock = std::chrono::steady_clock;

void check_input(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const RefineOptions& o) {
  const std::string fn = "refine_lengths: ";
  if (!(o.length_weight >= 0.0 && o.length_weight <= 1.0))
    throw mesh::InvalidInput(fn + "length_weight " + std::to_string(o.length_weight) +
                              " outside [0, 1]");
  if (o.max_iterations < 0)
    throw mesh::InvalidInput(fn + "max_iterations " + std::to_string(o.max_iterations) + " < 0");
  if (!(o.max_seconds > 0.0))
    throw mesh::InvalidInput(fn + "max_seconds " + std::to_string(o.max_seconds) + " not > 0");
  if (!(o.relative_tolerance >= 0.0 && o.relative_tolerance < 1.0))
    throw mesh::InvalidInput(fn + "relative_tolerance " + std::to_string(o.relative_tolerance) +
                              " outside [0, 1)");
  if (!(o.stop_distortion >= 0.0) || !std::isfinite(o.stop_distortion))
    throw mesh::InvalidInput(fn + "stop_distortion " + std::to_string(o.stop_distortion) + " not finite and >= 0");
  if (o.threads < 0) throw mesh::InvalidInput(fn + "threads " + std::to_string(o.threads) + " < 0");
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw mesh::InvalidInput(fn + "mesh V must be #V x 3 and F #F x 3");
  if (UV.rows() != mesh.V.rows() || UV.cols() != 2)
    throw mesh::InvalidInput(fn + "UV is " + std::to_string(UV.rows()) + " x " +
                              std::to_string(UV.cols()) + ", expected " +
                              std::to_string(mesh.V.rows()) + " x 2");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.num_vertices())
        throw mesh::InvalidInput(fn + "face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(mesh.F(f, k)) + " outside [0, " +
                                  std::to_string(mesh.num_vertices()) + ")");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (!mesh.V.row(v).allFinite())
        throw mesh::InvalidInput(fn + "vertex " + std::to_string(v) + " has a non-finite position");
      if (!UV.row(v).allFinite())
        throw mesh::InvalidInput(fn + "vertex " + std::to_string(v) + " has a non-finite UV");
    }
}

}  // namespace

std::string to_string(RefineTermination termination) {
  switch (termination) {
    case RefineTermination::converged: return "converged";
    case RefineTermination::max_iterations: return "max_iterations";
    case RefineTermination::max_seconds: return "max_seconds";
    case RefineTermination::cancelled: return "cancelled";
    case RefineTermination::refused_flipped_input: return "refused_flipped_input";
    case RefineTermination::failed: return "failed";
  }
  return "failed";
}

TriangleResiduals refine_triangle_residuals(const Eigen::Matrix3d& P,
                                            const Eigen::Matrix<double, 3, 2>& Q,
                                            double sqrt_weight, double w) {
  TriangleResiduals out;
  TriangleFrame frame;
  if (!triangle_frame(P.row(0).transpose(), P.row(1).transpose(), P.row(2).transpose(), &frame))
    return out;
  const double q[6] = {Q(0, 0), Q(0, 1), Q(1, 0), Q(1, 1), Q(2, 0), Q(2, 1)};
  double r[3], jac[18];
  if (!evaluate_triangle(frame, q, sqrt_weight, w, r, jac)) return out;
  out.valid = true;
  out.residuals = Eigen::Vector3d(r[0], r[1], r[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) out.jacobian(i, j) = jac[6 * i + j];
  return out;
}

namespace {

void check_vertex_rank(const mesh::TriMesh& mesh, const std::vector<int>& vertex_rank) {
  if (!vertex_rank.empty() && static_cast<int>(vertex_rank.size()) != mesh.num_vertices())
    throw mesh::InvalidInput("refine_lengths: vertex_rank has " + std::to_string(vertex_rank.size()) +
                              " entries for " + std::to_string(mesh.num_vertices()) + " vertices");
}

double uv_area(const mesh::TriMesh& mesh, const Eigen::MatrixXd& X, int f) {
  return mesh::signed_area_2d(X.row(mesh.F(f, 0)).transpose(), X.row(mesh.F(f, 1)).transpose(),
                               X.row(mesh.F(f, 2)).transpose());
}

// Per-face frames and 3D areas, the charts (connected components of faces).
RefineCharts face_frames(const mesh::TriMesh& mesh) {
  const int nf = mesh.num_faces();
  RefineCharts charts;
  charts.topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  charts.of_face = mesh::face_components(charts.topo, &charts.count);
  charts.frames.resize(nf);
  charts.has_frame.assign(nf, 0);
  charts.area3.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
    charts.has_frame[f] = triangle_frame(p0, p1, p2, &charts.frames[f]);
    charts.area3(f) = charts.has_frame[f] ? mesh::triangle_area(p0, p1, p2) : 0.0;
  }
  const double total_area = charts.area3.sum();
  charts.alpha.assign(nf, 0.0);
  for (int f = 0; f < nf; ++f)
    if (charts.has_frame[f]) charts.alpha[f] = std::sqrt(charts.area3(f) / total_area);
  charts.of_vertex.assign(mesh.num_vertices(), -1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) charts.of_vertex[mesh.F(f, k)] = charts.of_face(f);
  return charts;
}

// Per-chart uniform scale about the chart's vertex centroid to UV area = 3D area.
void normalize_areas(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, RefineCharts& charts) {
  const int nv = mesh.num_vertices(), num_charts = charts.count;
  std::vector<double> chart_area3(num_charts, 0.0), chart_area_uv(num_charts, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    chart_area3[charts.of_face(f)] += charts.area3(f);
    if (charts.has_frame[f]) chart_area_uv[charts.of_face(f)] += uv_area(mesh, UV, f);
  }
  std::vector<double> scale(num_charts, 1.0);
  Eigen::MatrixXd centroid = Eigen::MatrixXd::Zero(num_charts, 2);
  std::vector<int> chart_vertices(num_charts, 0);
  for (int v = 0; v < nv; ++v) {
    if (charts.of_vertex[v] < 0) continue;
    centroid.row(charts.of_vertex[v]) += UV.row(v);
    ++chart_vertices[charts.of_vertex[v]];
  }
  for (int c = 0; c < num_charts; ++c) {
    centroid.row(c) /= std::max(chart_vertices[c], 1);
    if (chart_area3[c] > 0.0 && chart_area_uv[c] > 0.0)
      scale[c] = std::sqrt(chart_area3[c] / chart_area_uv[c]);
    else
      ++charts.unscaled_charts;
  }
  charts.X = UV;
  for (int v = 0; v < nv; ++v) {
    const int c = charts.of_vertex[v];
    if (c >= 0) charts.X.row(v) = centroid.row(c) + scale[c] * (UV.row(v) - centroid.row(c));
  }
}

// Faces with a frame whose normalized det J is at or below kMinAreaRatio.
int count_flips(const mesh::TriMesh& mesh, const RefineCharts& charts, const Eigen::MatrixXd& Y) {
  int flips = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (charts.has_frame[f] && !(uv_area(mesh, Y, f) / charts.area3(f) > kMinAreaRatio)) ++flips;
  return flips;
}

// E at the interleaved (u, v) parameters; infinite where a triangle is flipped.
double energy_of(const mesh::TriMesh& mesh, const RefineCharts& charts, double w, const std::vector<double>& p) {
  double sum = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!charts.has_frame[f]) continue;
    const int i0 = mesh.F(f, 0), i1 = mesh.F(f, 1), i2 = mesh.F(f, 2);
    const double q[6] = {p[2 * i0], p[2 * i0 + 1], p[2 * i1], p[2 * i1 + 1], p[2 * i2], p[2 * i2 + 1]};
    double r[3];
    if (!evaluate_triangle(charts.frames[f], q, charts.alpha[f], w, r, nullptr))
      return std::numeric_limits<double>::infinity();
    sum += 0.5 * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  }
  return sum;
}

// Final check: flip-free and not worse, else the normalized start.
void keep_if_better(const mesh::TriMesh& mesh, const RefineCharts& charts, double w, const std::vector<double>& params,
                    RefineResult& result) {
  result.energy_after = energy_of(mesh, charts, w, params);
  Eigen::MatrixXd Y = charts.X;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (charts.of_vertex[v] < 0) continue;
    Y(v, 0) = params[2 * v];
    Y(v, 1) = params[2 * v + 1];
  }
  result.flipped_after = count_flips(mesh, charts, Y);
  if (result.flipped_after > 0 || !(result.energy_after <= result.energy_before)) {
    result.warnings.push_back("refine_lengths: refined layout had " + std::to_string(result.flipped_after) +
                              " flips and energy " + std::to_string(result.energy_after) + " (start " +
                              std::to_string(result.energy_before) + "); returned the area-normalized input");
    result.termination = RefineTermination::failed;
    Y = charts.X;
    result.energy_after = result.energy_before;
    result.flipped_after = 0;
  }
  result.UV = Y;
}

// The charts whose boundary crosses itself in result.UV.
void check_boundaries(const RefineCharts& charts, RefineResult& result) {
  const mesh::EdgeTopology& topo = charts.topo;
  std::vector<std::vector<std::pair<int, int>>> chart_segments(charts.count);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e))
      chart_segments[charts.of_face(topo.EF(e, 0))].emplace_back(topo.EV(e, 0), topo.EV(e, 1));
  for (int c = 0; c < charts.count; ++c)
    if (boundary_overlaps(chart_segments[c], result.UV)) result.overlapping_charts.push_back(c);
  result.boundary_self_overlap = !result.overlapping_charts.empty();
  if (result.boundary_self_overlap)
    result.warnings.push_back("refine_lengths: " + std::to_string(result.overlapping_charts.size()) +
                              " charts have a self-overlapping boundary (first: chart " +
                              std::to_string(result.overlapping_charts.front()) + ")");
}

// Refuses a layout that already has flipped triangles: the UV is returned unchanged.
void refuse_flipped(int flipped, RefineResult& result) {
  result.flipped_before = result.flipped_after = flipped;
  result.energy_before = result.energy_after = std::numeric_limits<double>::quiet_NaN();
  result.termination = RefineTermination::refused_flipped_input;
  result.warnings.push_back("refine_lengths: input has " + std::to_string(flipped) +
                            " flipped or collapsed UV triangles; refinement skipped, UV unchanged");
}

RefineResult refine_in_unit_size(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                 const RefineOptions& options, const std::vector<int>& vertex_rank) {
  const auto start = Clock::now();
  check_input(mesh, UV, options);
  check_vertex_rank(mesh, vertex_rank);
  const int nv = mesh.num_vertices();
  const double w = options.length_weight;
  RefineResult result;
  result.UV = UV;
  if (mesh.num_faces() == 0) {
    result.termination = RefineTermination::converged;
    result.seconds = mesh::seconds_since(start);
    return result;
  }

  RefineCharts charts = face_frames(mesh);
  result.charts = charts.count;
  normalize_areas(mesh, UV, charts);
  const int flipped = count_flips(mesh, charts, charts.X);
  if (flipped > 0) {
    refuse_flipped(flipped, result);
    result.seconds = mesh::seconds_since(start);
    return result;
  }
  if (charts.unscaled_charts > 0)
    result.warnings.push_back("refine_lengths: " + std::to_string(charts.unscaled_charts) +
                              " charts with zero 3D or UV area were not rescaled");

  std::vector<double> params(2 * static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    params[2 * v] = charts.X(v, 0);
    params[2 * v + 1] = charts.X(v, 1);
  }
  result.energy_before = energy_of(mesh, charts, w, params);
  refine_parts(mesh, charts, options, vertex_rank, start, params, result);
  keep_if_better(mesh, charts, w, params, result);
  if (options.check_boundary_overlap) check_boundaries(charts, result);
  result.seconds = mesh::seconds_since(start);
  return result;
}

}  // namespace

// Ceres' trust-region radius and parameter tolerance are absolute, so the solve runs in
// units where the total 3D area is 1 and the UVs are centred: the result is then the same,
// up to that similarity, at any scale and position (issue 8).
RefineResult refine_lengths(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV, const RefineOptions& options,
                            const std::vector<int>& vertex_rank) {
  const bool indices_valid = cut_mesh.F.size() == 0 || (cut_mesh.F.minCoeff() >= 0 && cut_mesh.F.maxCoeff() < cut_mesh.num_vertices());
  if (cut_mesh.num_faces() == 0 || UV.rows() != cut_mesh.num_vertices() || UV.cols() != 2 || !indices_valid ||
      !cut_mesh.V.allFinite())
    return refine_in_unit_size(cut_mesh, UV, options, vertex_rank);  // its checks name the problem
  const double area = mesh::face_areas(cut_mesh).sum();
  const double unit = area > 0 && std::isfinite(area) ? std::sqrt(area) : 1.0;
  mesh::TriMesh scaled;
  const Eigen::RowVector3d centre = cut_mesh.V.colwise().mean();
  scaled.V = (cut_mesh.V.rowwise() - centre) / unit;
  scaled.F = cut_mesh.F;
  const Eigen::RowVector2d uv_centre = UV.allFinite() ? Eigen::RowVector2d(UV.colwise().mean()) : Eigen::RowVector2d::Zero();
  RefineResult result = refine_in_unit_size(scaled, (UV.rowwise() - uv_centre) / unit, options, vertex_rank);
  if (std::isnan(result.energy_before)) result.UV = UV;  // refused: the input exactly as given
  else result.UV = (result.UV * unit).rowwise() + uv_centre;
  return result;
}

}  // namespace abf
