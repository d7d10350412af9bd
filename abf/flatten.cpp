#include "abf/flatten.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "abf/angles_to_uv.h"
#include "abf/convex_embedding.h"
#include "abf/lscm.h"
#include "abf/shared_progress.h"
#include "abf/sparse_cholesky.h"
#include "abf/unfold_layout.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/topology.h"

namespace abf {

namespace {

void validate(const mesh::TriMesh& mesh) {
  if (mesh.num_faces() == 0) throw mesh::InvalidInput("abf::flatten: mesh has no faces");
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw mesh::InvalidInput("abf::flatten: V must be #V x 3 and F #F x 3");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.num_vertices())
        throw mesh::InvalidInput("abf::flatten: face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(mesh.F(f, k)) + " out of range");
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (!mesh.V.row(v).allFinite())
      throw mesh::InvalidInput("abf::flatten: vertex " + std::to_string(v) + " has a non-finite position");
}

// UV angles of a laid-out chart, 3F.
Eigen::VectorXd uv_angles(const mesh::TriMesh& chart, const Eigen::MatrixXd& UV) {
  Eigen::VectorXd angles(3 * chart.num_faces());
  for (int f = 0; f < chart.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      angles(3 * f + k) = mesh::angle_at_2d(UV.row(chart.F(f, k)).transpose(),
                                             UV.row(chart.F(f, (k + 1) % 3)).transpose(),
                                             UV.row(chart.F(f, (k + 2) % 3)).transpose());
  return angles;
}

// A chart's layout so far, the angles behind it, and what the fallbacks need.
struct ChartLayout {
  Layout layout;
  Eigen::VectorXd angles;
  bool done = false;                  // ABF++ converged and its angles were laid out
  std::optional<Layout> unconverged;  // the layout of angles that missed the tolerance
  Eigen::VectorXd unconverged_angles;
  Eigen::VectorXd abf_angles;         // ABF++'s angles, converged or not (finite)
};

// ABF++'s angles and their layout; not done when they did not converge or could not be
// laid out.
ChartLayout abf_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, const AbfOptions& options,
                       ChartFlattening& out, double& seconds_solve, double& seconds_layout) {
  ChartLayout cl;
  const AnglesResult angles_result = flatten_angles(chart, topo, options, out.rank);
  if (angles_result.corner_angles.allFinite()) cl.abf_angles = angles_result.corner_angles;
  seconds_solve += angles_result.seconds;
  out.iterations = angles_result.iterations;
  out.residual_history = angles_result.residual_history;
  if (angles_result.converged) {
    try {
      cl.layout = angles_to_uv(chart, topo, angles_result.corner_angles, {}, out.rank);
      cl.angles = angles_result.corner_angles;
      cl.done = true;
      if (angles_result.clamped_angles > 0)
        out.warnings.push_back(std::to_string(angles_result.clamped_angles) + " ABF angles sit on the min_angle clamp");
    } catch (const mesh::SolverFailure& e) {
      out.warnings.push_back(std::string("ABF layout failed (") + e.what() + "); used LSCM");
    }
    if (cl.done) seconds_layout += cl.layout.seconds;
    return cl;
  }
  // Not converged: the angles are still nearly consistent; their layout competes with
  // LSCM's and is kept when it has no more flipped triangles.
  try {
    if (angles_result.corner_angles.allFinite()) {
      cl.unconverged = angles_to_uv(chart, topo, angles_result.corner_angles, {}, out.rank);
      cl.unconverged_angles = angles_result.corner_angles;
    }
  } catch (const mesh::SolverFailure&) {
    cl.unconverged.reset();
  }
  out.warnings.push_back("ABF++ did not converge after " + std::to_string(angles_result.iterations) +
                         " Newton steps (" + angles_result.failure + ")");
  return cl;
}

// LSCM's layout, unless the unconverged ABF++ layout flips no more triangles.
void lscm_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, ChartLayout& cl, ChartFlattening& out,
                 double& seconds_layout) {
  try {
    cl.layout = lscm(chart, topo, {}, out.rank);
  } catch (const mesh::SolverFailure& e) {
    // Too ill-conditioned to factor (the conformal bending of a very long strip is nearly
    // free): unfold ABF++'s angles, or the 3D ones, triangle by triangle instead.
    const bool from_abf = cl.abf_angles.size() == 3 * chart.num_faces();
    cl.layout = unfold_layout(chart, topo, from_abf ? cl.abf_angles : mesh::corner_angles(chart));
    out.warnings.push_back(std::string("LSCM failed (") + e.what() + "); laid out by unfolding the " +
                           (from_abf ? "ABF++" : "3D") + " angles");
    cl.unconverged.reset();
  }
  seconds_layout += cl.layout.seconds;
  if (cl.unconverged && cl.unconverged->flipped_triangles <= cl.layout.flipped_triangles) {
    out.warnings.push_back("kept the unconverged ABF++ layout (" + std::to_string(cl.unconverged->flipped_triangles) +
                           " flipped triangles, LSCM " + std::to_string(cl.layout.flipped_triangles) + ")");
    cl.layout = std::move(*cl.unconverged);
    cl.angles = cl.unconverged_angles;
  } else {
    if (cl.unconverged) out.warnings.push_back("used LSCM");
    cl.angles = uv_angles(chart, cl.layout.UV);
    out.method = Method::lscm;
  }
}

// Both solvers flip (CAD slivers and needles): Tutte's embedding cannot, and the length
// refinement can start from it.
void convex_fallback(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, ChartLayout& cl,
                     ChartFlattening& out, double& seconds_layout) {
  if (cl.layout.flipped_triangles > 0) {
    Layout convex = convex_embedding(chart, topo);
    out.warnings.push_back(std::to_string(cl.layout.flipped_triangles) + " flipped triangles (" +
                           to_string(out.method) + "); convex embedding: " + std::to_string(convex.flipped_triangles));
    if (convex.flipped_triangles < cl.layout.flipped_triangles) {
      seconds_layout += convex.seconds;
      cl.layout = std::move(convex);
      cl.angles = uv_angles(chart, cl.layout.UV);
      out.method = Method::convex;
    }
  }
  if (cl.layout.flipped_triangles > 0)
    out.warnings.push_back(std::to_string(cl.layout.flipped_triangles) + " flipped triangles remain (" +
                           to_string(out.method) + ")");
}

// ABF++ (or LSCM) on one chart with the fallbacks of flatten(): the unconverged angles'
// layout when it flips no more than LSCM's, Tutte's embedding when both flip.
ChartFlattening flatten_chart(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo, const AbfOptions& options,
                              double& seconds_solve, double& seconds_layout) {
  ChartFlattening out;
  out.method = options.method;
  // One fill-reducing order for all of this chart's systems (ABF++, layout, LSCM): its
  // cost is counted in the first solve's time.
  const auto ordering_start = std::chrono::steady_clock::now();
  out.rank = fill_reducing_rank(chart.num_vertices(), topo.EV, chart.V);
  (options.method == Method::abf ? seconds_solve : seconds_layout) +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - ordering_start).count();

  ChartLayout cl;
  if (options.method == Method::abf) cl = abf_layout(chart, topo, options, out, seconds_solve, seconds_layout);
  if (!cl.done) lscm_layout(chart, topo, cl, out, seconds_layout);
  convex_fallback(chart, topo, cl, out, seconds_layout);
  out.flipped_triangles = cl.layout.flipped_triangles;
  out.UV = std::move(cl.layout.UV);
  out.corner_angles = std::move(cl.angles);
  return out;
}

// Hash of a chart's positions and faces, the key of ChartCache lookups (equality is
// checked on the full arrays).
size_t chart_hash(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const std::string_view v(reinterpret_cast<const char*>(V.data()), sizeof(double) * V.size());
  const std::string_view f(reinterpret_cast<const char*>(F.data()), sizeof(int) * F.size());
  return std::hash<std::string_view>{}(v) * 31 + std::hash<std::string_view>{}(f);
}

// Each component must be a disk: one boundary loop, Euler characteristic 1.
void require_disks(const mesh::EdgeTopology& topo, const Eigen::MatrixXi& F) {
  const std::vector<mesh::ComponentStats> stats = mesh::component_stats(topo, F);
  for (int i = 0; i < static_cast<int>(stats.size()); ++i)
    if (stats[i].boundary_loops != 1 || stats[i].euler_characteristic != 1)
      throw mesh::InvalidInput("abf::flatten: component " + std::to_string(i) + " (" +
                                std::to_string(stats[i].faces) + " faces) is not a disk: " +
                                std::to_string(stats[i].boundary_loops) + " boundary loops, Euler characteristic " +
                                std::to_string(stats[i].euler_characteristic) + ", expected 1 and 1");
}

// A cached flattening of exactly this chart (same positions and faces), or null.
ChartFlattening* find_cached(const std::unordered_multimap<size_t, ChartFlattening*>& cached,
                             const mesh::TriMesh& chart) {
  const auto range = cached.equal_range(chart_hash(chart.V, chart.F));
  for (auto it = range.first; it != range.second; ++it)
    if (it->second->V.rows() == chart.V.rows() && it->second->F.rows() == chart.F.rows() &&
        it->second->V == chart.V && it->second->F == chart.F)
      return it->second;
  return nullptr;
}

// A chart's layout with its vertices in the cut mesh and its box (lower-left at 0).
struct Placed {
  std::vector<int> to_old;
  Eigen::MatrixXd UV;
  Eigen::Vector2d size;
};

// Shelf placement: rows about as wide as the square root of the summed box areas, with a
// gap relative to the total size so the result does not depend on units.
void place_on_shelves(const std::vector<Placed>& charts, Eigen::MatrixXd& UV) {
  double box_area = 0.0, widest = 0.0;
  for (const Placed& p : charts) box_area += p.size.x() * p.size.y(), widest = std::max(widest, p.size.x());
  const double gap = 0.02 * std::sqrt(box_area / std::max(1, static_cast<int>(charts.size())));
  const double row_width = std::max(widest, 1.2 * std::sqrt(box_area));
  double x = 0.0, y = 0.0, row_height = 0.0;
  for (const Placed& p : charts) {
    if (x > 0.0 && x + p.size.x() > row_width) {
      x = 0.0;
      y += row_height + gap;
      row_height = 0.0;
    }
    for (int i = 0; i < static_cast<int>(p.to_old.size()); ++i)
      UV.row(p.to_old[i]) = p.UV.row(i) + Eigen::RowVector2d(x, y);
    x += p.size.x() + gap;
    row_height = std::max(row_height, p.size.y());
  }
}

// The per-component outputs, sized, before any chart is solved.
void start_outputs(Flattening& out, int nf, int nv, Method method) {
  out.UV = Eigen::MatrixXd::Zero(nv, 2);
  out.corner_angles = Eigen::VectorXd::Zero(3 * nf);
  out.iterations.assign(out.components, 0);
  out.residual_history.assign(out.components, {});
  out.component_method.assign(out.components, method);
  out.vertex_rank.assign(nv, -1);
}

// A fresh flattening of one chart; whole_topo: the topology when the chart is the whole
// mesh, else null (the chart's own is built). The chart's progress goes to progress.
struct SolvedChart {
  ChartFlattening result;
  double seconds_solve = 0.0, seconds_layout = 0.0;
  bool reused = false;  // taken from the cache
};
SolvedChart solve_chart(const mesh::TriMesh& chart, const mesh::EdgeTopology* whole_topo, const AbfOptions& options,
                        std::function<bool(double)> progress) {
  AbfOptions chart_options = options;
  chart_options.progress = std::move(progress);
  SolvedChart out;
  if (whole_topo) {
    out.result = flatten_chart(chart, *whole_topo, chart_options, out.seconds_solve, out.seconds_layout);
  } else {
    const mesh::EdgeTopology chart_topo = mesh::build_edge_topology(chart.F, chart.num_vertices());
    out.result = flatten_chart(chart, chart_topo, chart_options, out.seconds_solve, out.seconds_layout);
  }
  return out;
}

// Every component's flattening: an identical chart's from the cache, else solved, the
// charts side by side (TBB; each chart's result does not depend on the others or on the
// order), largest first so that the last to finish is a small one. A single component
// using every vertex is solved in place (no copy of the mesh and its topology, a few hundred
// MB at 1M faces); otherwise copies receives each component's submesh.
std::vector<SolvedChart> solve_charts(const mesh::TriMesh& cut_mesh, const mesh::EdgeTopology& topo,
                                      const std::vector<std::vector<int>>& faces, bool whole_mesh,
                                      const AbfOptions& options, ChartCache* cache, std::vector<Placed>& charts,
                                      std::vector<std::optional<mesh::TriMesh>>& copies) {
  const int n = static_cast<int>(faces.size());
  std::vector<SolvedChart> solved(n);
  SharedProgress progress(options.progress, n);
  if (whole_mesh) {
    charts[0].to_old.resize(cut_mesh.num_vertices());
    std::iota(charts[0].to_old.begin(), charts[0].to_old.end(), 0);
    solved[0] = solve_chart(cut_mesh, &topo, options, progress.part(0, 1.0));
    return solved;
  }
  std::unordered_multimap<size_t, ChartFlattening*> cached;
  if (cache)
    for (ChartFlattening& c : cache->charts) cached.emplace(chart_hash(c.V, c.F), &c);
  std::vector<int> to_solve;
  for (int comp = 0; comp < n; ++comp) {
    copies[comp] = mesh::submesh(cut_mesh, faces[comp], &charts[comp].to_old);
    if (ChartFlattening* found = find_cached(cached, *copies[comp])) {
      solved[comp].result = std::move(*found);  // the old cache is replaced after; a moved-from entry no longer matches
      solved[comp].reused = true;
    } else {
      to_solve.push_back(comp);
    }
  }
  std::stable_sort(to_solve.begin(), to_solve.end(), [&](int a, int b) { return faces[a].size() > faces[b].size(); });
  const double nf = cut_mesh.num_faces();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, to_solve.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const int comp = to_solve[i];
      solved[comp] = solve_chart(*copies[comp], nullptr, options, progress.part(comp, faces[comp].size() / nf));
    }
  }, tbb::simple_partitioner());
  return solved;
}

// Copies component comp's flattening into the mesh-wide outputs; ranked: vertices ranked
// so far (the next chart's ranks start there).
void record_chart(int comp, const mesh::TriMesh& chart, const std::vector<int>& faces, const ChartFlattening& result,
                  Placed& placed, int& ranked, Flattening& out) {
  const std::string name = "component " + std::to_string(comp) + " (" + std::to_string(chart.num_faces()) + " faces)";
  for (const std::string& w : result.warnings) out.warnings.push_back(name + ": " + w);
  out.iterations[comp] = result.iterations;
  out.residual_history[comp] = result.residual_history;
  out.component_method[comp] = result.method;
  out.flipped_triangles += result.flipped_triangles;
  for (int i = 0; i < chart.num_vertices(); ++i) out.vertex_rank[placed.to_old[i]] = ranked + result.rank[i];
  ranked += chart.num_vertices();
  for (int i = 0; i < chart.num_faces(); ++i)
    out.corner_angles.segment<3>(3 * faces[i]) = result.corner_angles.segment<3>(3 * i);
  placed.UV = result.UV;
  placed.size = placed.UV.colwise().maxCoeff().transpose();  // lower-left corner is at (0, 0)
}

// abf iff every component used ABF, else convex if any component needed it, else lscm.
Method method_used(const std::vector<Method>& component_method) {
  auto used = [&](Method m) { return std::count(component_method.begin(), component_method.end(), m) > 0; };
  return used(Method::convex) ? Method::convex : used(Method::lscm) ? Method::lscm : Method::abf;
}

}  // namespace

Flattening flatten(const mesh::TriMesh& cut_mesh, const AbfOptions& options, ChartCache* cache) {
  validate(cut_mesh);
  const int nf = cut_mesh.num_faces(), nv = cut_mesh.num_vertices();
  const mesh::EdgeTopology topo = mesh::build_edge_topology(cut_mesh.F, nv);
  Flattening out;
  out.face_component = mesh::face_components(topo, &out.components);
  require_disks(topo, cut_mesh.F);
  std::vector<std::vector<int>> faces(out.components);
  for (int f = 0; f < nf; ++f) faces[out.face_component(f)].push_back(f);
  start_outputs(out, nf, nv, options.method);

  std::vector<Placed> charts(out.components);
  bool whole_mesh = out.components == 1;
  for (int v = 0; v < nv && whole_mesh; ++v) whole_mesh = topo.vertex_corner(v) >= 0;
  std::vector<std::optional<mesh::TriMesh>> copies(out.components);
  std::vector<SolvedChart> solved = solve_charts(cut_mesh, topo, faces, whole_mesh, options, cache, charts, copies);
  std::vector<ChartFlattening> next_cache;
  int ranked = 0;
  for (int comp = 0; comp < out.components; ++comp) {
    const mesh::TriMesh& chart = whole_mesh ? cut_mesh : *copies[comp];
    ChartFlattening& result = solved[comp].result;
    out.seconds_solve += solved[comp].seconds_solve;
    out.seconds_layout += solved[comp].seconds_layout;
    record_chart(comp, chart, faces[comp], result, charts[comp], ranked, out);
    if (cache && copies[comp]) {
      result.V = std::move(copies[comp]->V);
      result.F = std::move(copies[comp]->F);
      next_cache.push_back(std::move(result));
    }
  }
  out.reused_charts = static_cast<int>(std::count_if(solved.begin(), solved.end(), [](const SolvedChart& c) { return c.reused; }));
  if (cache) cache->charts = std::move(next_cache);
  for (int& r : out.vertex_rank)
    if (r < 0) r = ranked++;  // vertices no face uses
  out.method_used = method_used(out.component_method);
  place_on_shelves(charts, out.UV);
  return out;
}

}  // namespace abf
