#include "pipeline/report/run_stats.h"

#include <algorithm>
#include <limits>

#include "seams/mesh/geometry.h"

namespace report {

double face_energy(const abf::FaceDistortion& f) {
  return f.s1 * f.s1 + 1 / (f.s1 * f.s1) + f.s2 * f.s2 + 1 / (f.s2 * f.s2);
}

double face_angle_error(const abf::FaceDistortion& f) {
  return (f.angle_error[0] + f.angle_error[1] + f.angle_error[2]) / 3;
}

double face_area_ratio(const abf::FaceDistortion& f) {
  const double j = f.s1 * f.s2;
  return std::max(j, 1 / j);
}

std::vector<int> result_seam_edges(const pipeline::RunResult& r) {
  const mesh::EdgeTopology& topo = r.prepared.topology;
  const Eigen::VectorXi& chart = r.packing.face_chart;
  const std::vector<bool>& cut = r.cut.seams.is_seam_edge;
  std::vector<int> edges;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const bool cut_here = e < static_cast<int>(cut.size()) && cut[e];
    if (cut_here || chart(topo.EF(e, 0)) != chart(topo.EF(e, 1))) edges.push_back(e);
  }
  return edges;
}

const std::vector<double>& area_histogram_edges() {
  static const std::vector<double> edges{1.0, 1.01, 1.02, 1.05, 1.1, 1.2, 1.5, 2.0, 3.0};
  return edges;
}

namespace {

struct ChartSums {
  int faces = 0, corners = 0;
  double area = 0, evaluated_area = 0, energy = 0, angle = 0, seam = 0;
};

std::vector<ChartSums> chart_sums(const pipeline::RunResult& r, const abf::FaceDistortions& faces,
                                  const std::vector<int>& seam_edges) {
  const Eigen::VectorXi& chart = r.packing.face_chart;
  const Eigen::VectorXd area = mesh::face_areas(r.prepared.surface);
  std::vector<ChartSums> sums(std::max(r.packing.charts, chart.size() ? chart.maxCoeff() + 1 : 0));
  for (int f = 0; f < chart.size(); ++f) {
    ChartSums& s = sums[chart(f)];
    const abf::FaceDistortion& d = faces.faces[f];
    ++s.faces;
    s.area += area(f);
    if (!d.evaluated) continue;
    s.evaluated_area += d.area;
    s.energy += d.area * face_energy(d);
    s.angle += d.angle_error[0] + d.angle_error[1] + d.angle_error[2];
    s.corners += 3;
  }
  const mesh::EdgeTopology& topo = r.prepared.topology;
  for (int e : seam_edges) {
    const double length = (r.prepared.surface.V.row(topo.EV(e, 0)) - r.prepared.surface.V.row(topo.EV(e, 1))).norm();
    sums[chart(topo.EF(e, 0))].seam += length;
    sums[chart(topo.EF(e, 1))].seam += length;
  }
  return sums;
}

std::vector<HistogramBin> area_histogram(const abf::FaceDistortions& faces, int& unevaluated) {
  const std::vector<double>& edges = area_histogram_edges();
  std::vector<HistogramBin> bins(edges.size());
  for (size_t b = 0; b < edges.size(); ++b) {
    bins[b].lower = edges[b];
    bins[b].upper = b + 1 < edges.size() ? edges[b + 1] : std::numeric_limits<double>::infinity();
  }
  unevaluated = 0;
  for (const abf::FaceDistortion& f : faces.faces) {
    if (!f.evaluated) {
      ++unevaluated;
      continue;
    }
    const auto upper = std::upper_bound(edges.begin(), edges.end(), face_area_ratio(f));
    ++bins[std::max<long>(0, upper - edges.begin() - 1)].faces;  // ratios are >= 1; rounding below goes first
  }
  return bins;
}

}  // namespace

void add_chart_statistics(const pipeline::RunResult& r, const abf::FaceDistortions& faces,
                          const std::vector<int>& seam_edges, ReportRun& run) {
  const std::vector<ChartSums> sums = chart_sums(r, faces, seam_edges);
  double total_area = 0;
  for (const ChartSums& s : sums) total_area += s.area;
  run.chart_rows.clear();
  for (size_t c = 0; c < sums.size(); ++c) {
    const ChartSums& s = sums[c];
    ChartRow row;
    row.chart = static_cast<int>(c);
    row.faces = s.faces;
    row.area_share = total_area > 0 ? s.area / total_area : 0.0;
    row.distortion = s.evaluated_area > 0 ? s.energy / s.evaluated_area : 4.0;
    row.angle_error = s.corners > 0 ? s.angle / s.corners : 0.0;
    row.seam_length = s.seam;
    run.chart_rows.push_back(row);
  }
  run.area_histogram = area_histogram(faces, run.unevaluated_faces);
}

}  // namespace report
