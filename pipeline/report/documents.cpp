// report.json and report.md; report.html is html.cpp.
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/report/definitions.h"
#include "pipeline/report/pictures.h"
#include "pipeline/report/report.h"
#include "pipeline/surface_counts_json.h"

namespace report {
namespace {

namespace fs = std::filesystem;

nlohmann::json metrics_json(const abf::UvMetrics& m) {
  return {{"flippedTriangles", m.flipped_triangles},
          {"angleDistortionMean", m.angle_distortion_mean},
          {"angleDistortionMax", m.angle_distortion_max},
          {"conformalMean", m.conformal_mean},
          {"conformalMax", m.conformal_max},
          {"areaDistortionMean", m.area_distortion_mean},
          {"areaDistortionMax", m.area_distortion_max},
          {"logAreaDistortionMean", m.log_area_distortion_mean},
          {"stretchL2", m.stretch_l2},
          {"stretchLinf", m.stretch_linf},
          {"symmetricDirichletMean", m.symmetric_dirichlet_mean},
          {"symmetricDirichletMax", m.symmetric_dirichlet_max}};
}

nlohmann::json charts_json(const ReportRun& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ChartRow& c : r.chart_rows)
    rows.push_back({{"chart", c.chart}, {"faces", c.faces}, {"area_share", c.area_share}, {"E_d", c.distortion},
                    {"angle_error", c.angle_error}, {"seam_length", c.seam_length}});
  return rows;
}

nlohmann::json histogram_json(const ReportRun& r) {
  nlohmann::json bins = nlohmann::json::array();
  for (const HistogramBin& b : r.area_histogram)
    bins.push_back({{"lower", b.lower}, {"upper", std::isfinite(b.upper) ? nlohmann::json(b.upper) : nlohmann::json()},
                    {"faces", b.faces}});
  return {{"bins", bins}, {"unevaluated_faces", r.unevaluated_faces}};
}

nlohmann::json captions_json(const std::vector<Picture>& pictures) {
  nlohmann::json j = nlohmann::json::object();
  for (const Picture& p : pictures) j[p.file] = p.caption;
  return j;
}

nlohmann::json run_json(const ReportRun& r) {
  nlohmann::json times = nlohmann::json::object();
  for (const auto& t : r.times) times[t.stage] = t.seconds;
  return {{"name", r.name},
          {"spanning_tree", r.spanning_tree},
          {"bounded", r.bounded},
          {"r", r.r},
          {"refined", r.refined},
          {"faces", r.faces},
          {"selected_nodes", r.selected_nodes},
          {"seam_edges", r.seam_edges},
          {"seam_length", r.seam_length},
          {"seam_length_normalized", r.seam_length_normalized},
          {"visible_seam_length", r.visible_seam_length},
          {"charts", r.charts},
          {"E_d", 4 * r.metrics.symmetric_dirichlet_mean},
          {"overlap_fraction", r.overlap_fraction},
          {"utilization", r.utilization},
          {"metrics", metrics_json(r.metrics)},
          {"chart_table", charts_json(r)},
          {"area_distortion_histogram", histogram_json(r)},
          {"captions", captions_json(r.pictures)},
          {"seconds", times},
          {"warnings", r.warnings}};
}

}  // namespace

std::string report_json(const Report& report) {
  nlohmann::json j = pipeline::surface_counts_json({.file = report.file, .vertices = report.vertices,
                                                    .faces = report.faces, .components = report.components,
                                                    .boundary_loops = report.boundary_loops, .genus = report.genus});
  j["area"] = report.area;
  j["definitions"] = metric_definitions_text();
  j["pictures"] = report.pictures;
  j["comparison_captions"] = captions_json(report.comparison);
  j["runs"] = nlohmann::json::array();
  for (const ReportRun& r : report.runs) j["runs"].push_back(run_json(r));
  return j.dump(2) + "\n";
}

std::string report_markdown(const Report& report) {
  std::ostringstream md;
  md << "# texflat report: " << fs::path(report.file).filename().string() << "\n\n"
     << report.faces << " faces, " << report.vertices << " vertices, " << report.components << " components, genus "
     << report.genus << ", " << report.boundary_loops << " boundary loops.\n\n"
     << "| run | charts | seam length | E_d | angle error | area distortion | flips |\n"
     << "|---|--:|--:|--:|--:|--:|--:|\n";
  for (const ReportRun& r : report.runs)
    md << "| " << r.short_name << " | " << r.charts << " | " << format_number(r.seam_length_normalized) << " | "
       << format_number(4 * r.metrics.symmetric_dirichlet_mean) << " | "
       << format_number(r.metrics.angle_distortion_mean) << "° | " << format_number(r.metrics.area_distortion_mean)
       << " | " << r.metrics.flipped_triangles << " |\n";
  md << "\n" << metric_definitions_markdown() << "\n\n"
     << "Pictures, per-chart tables and histograms: report.html; every number: report.json.\n";
  return md.str();
}

}  // namespace report
