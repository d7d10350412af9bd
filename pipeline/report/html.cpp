// report.html: a summary table, the paper's before/after comparison, one section per refined
// spanning-tree run (pictures, chart table, histogram), the definitions. Self-contained.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "pipeline/report/definitions.h"
#include "pipeline/report/heat_scale.h"
#include "pipeline/report/pictures.h"
#include "pipeline/report/report.h"
#include "texture/io/base64.h"

namespace report {
namespace {

namespace fs = std::filesystem;

constexpr int kChartRowsShown = 12;  // the largest charts; the others share one row

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:980px;margin:1.5em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}"
    "td:first-child,th:first-child{text-align:left}section{border-top:2px solid #888;margin-top:2em}"
    ".row{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0}figcaption{font-size:85%;max-width:300px}"
    ".views figure{width:225px;text-align:center}.views img{width:225px;height:225px}.panels img{width:300px;height:300px}"
    ".bar{height:12px;width:300px}.ticks{display:flex;justify-content:space-between;width:300px;font-size:80%}";

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string figure(const Picture& p) {
  return "<figure><img alt=\"" + escape(p.caption) + "\" src=\"data:image/png;base64," + io::base64(p.png) +
         "\"><figcaption>" + escape(p.label.empty() ? p.caption : p.label) + "</figcaption></figure>";
}

std::string color_bar(const HeatScale& s) {
  const double middle =
      s.logarithmic ? s.offset + std::sqrt((s.low - s.offset) * (s.high - s.offset)) : (s.low + s.high) / 2;
  return "<div><div class=\"bar\" style=\"background:" + heat_gradient_css() + "\"></div><div class=\"ticks\"><span>" +
         format_number(s.low) + s.unit + "</span><span>" + escape(s.quantity) + " " + format_number(middle) + s.unit +
         (s.logarithmic ? " (log scale)" : "") + "</span><span>" + format_number(s.high) + s.unit +
         " or more</span></div></div>";
}

void summary_table(std::ostream& html, const Report& report) {
  html << "<table><tr><th>run</th><th>charts</th><th>seam edges</th><th>seam length</th><th>E_d</th>"
          "<th>angle error</th><th>area distortion</th><th>flips</th><th>L2 stretch</th><th>overlap</th></tr>";
  for (const ReportRun& r : report.runs)
    html << "<tr><td>" << escape(r.name) << "</td><td>" << r.charts << "</td><td>" << r.seam_edges << "</td><td>"
         << format_number(r.seam_length_normalized) << "</td><td>" << format_number(4 * r.metrics.symmetric_dirichlet_mean)
         << "</td><td>" << format_number(r.metrics.angle_distortion_mean) << "°</td><td>"
         << format_number(r.metrics.area_distortion_mean) << "</td><td>" << r.metrics.flipped_triangles << "</td><td>"
         << format_number(r.metrics.stretch_l2) << "</td><td>" << format_number(r.overlap_fraction) << "</td></tr>";
  html << "</table>";
}

void comparison_section(std::ostream& html, const Report& report) {
  if (report.comparison.size() != 4) return;
  html << "<section><h2>Before and after cutting</h2><p>As in the paper's figures: the same model flattened with only "
          "the cuts its topology needs (left) and with the spanning-tree seams (right), both refined. Each face "
          "coloured by its angle error (top) and area distortion (bottom).</p>";
  for (int row = 0; row < 2; ++row) {
    html << "<div class=\"row panels\">" << figure(report.comparison[2 * row]) << figure(report.comparison[2 * row + 1])
         << "</div>" << color_bar(row == 0 ? angle_scale() : area_scale());
  }
  html << "</section>";
}

void chart_row(std::ostream& html, const std::string& name, int faces, double share, const std::string& energy,
               const std::string& angle, double seam) {
  html << "<tr><td>" << name << "</td><td>" << faces << "</td><td>" << format_number(100 * share) << "%</td><td>"
       << energy << "</td><td>" << angle << "</td><td>" << format_number(seam) << "</td></tr>";
}

void chart_table(std::ostream& html, const ReportRun& run) {
  std::vector<ChartRow> rows = run.chart_rows;
  std::stable_sort(rows.begin(), rows.end(), [](const ChartRow& a, const ChartRow& b) { return a.area_share > b.area_share; });
  html << "<table class=\"charts\"><tr><th>chart</th><th>faces</th><th>area share</th><th>E_d</th><th>angle error</th>"
          "<th>seam length (3D)</th></tr>";
  ChartRow others;
  int hidden = 0;
  double total_seam = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const ChartRow& c = rows[i];
    total_seam += c.seam_length;
    if (static_cast<int>(i) < kChartRowsShown) {
      chart_row(html, std::to_string(c.chart), c.faces, c.area_share, format_number(c.distortion),
                format_number(c.angle_error) + "°", c.seam_length);
      continue;
    }
    ++hidden;
    others.faces += c.faces;
    others.area_share += c.area_share;
    others.seam_length += c.seam_length;
  }
  if (hidden > 0) chart_row(html, std::to_string(hidden) + (hidden == 1 ? " smaller chart" : " smaller charts"), others.faces, others.area_share, "", "", others.seam_length);
  const int faces = std::accumulate(rows.begin(), rows.end(), 0, [](int n, const ChartRow& c) { return n + c.faces; });
  html << "</table><p class=\"chart-caption\">" << rows.size() << " charts, " << faces << " faces; seam length "
       << format_number(total_seam) << " in 3D units over the charts = twice the run's " << format_number(run.seam_length)
       << ".</p>";
}

void histogram(std::ostream& html, const ReportRun& run) {
  int most = 1;
  for (const HistogramBin& b : run.area_histogram) most = std::max(most, b.faces);
  const int bar = 52, height = 110;
  html << "<svg class=\"histogram\" width=\"" << bar * run.area_histogram.size() + 10 << "\" height=\"" << height + 40
       << "\" font-size=\"10\" font-family=\"sans-serif\">";
  for (size_t i = 0; i < run.area_histogram.size(); ++i) {
    const HistogramBin& b = run.area_histogram[i];
    const int h = static_cast<int>(std::lround(static_cast<double>(height - 12) * b.faces / most));
    const int x = static_cast<int>(i) * bar + 5;
    html << "<rect x=\"" << x << "\" y=\"" << height - h << "\" width=\"" << bar - 4 << "\" height=\"" << h
         << "\" fill=\"#3b528b\"/><text x=\"" << x + bar / 2 - 2 << "\" y=\"" << height - h - 2
         << "\" text-anchor=\"middle\">" << b.faces << "</text><text x=\"" << x + bar / 2 - 2 << "\" y=\"" << height + 14
         << "\" text-anchor=\"middle\">" << format_number(b.lower)
         << (std::isfinite(b.upper) ? "–" + format_number(b.upper) : std::string("+")) << "</text>";
  }
  html << "</svg><p>Faces by area distortion max(s1 s2, 1/(s1 s2))";
  if (run.unevaluated_faces > 0) html << "; " << run.unevaluated_faces << " degenerate faces in no bin";
  html << ".</p>";
}

void run_section(std::ostream& html, const ReportRun& run) {
  html << "<section id=\"" << run.tag << "\"><h2>" << escape(run.name) << "</h2><p>" << run.charts << " charts, "
       << run.seam_edges << " seam edges, seam length " << format_number(run.seam_length_normalized)
       << " √area, E_d " << format_number(4 * run.metrics.symmetric_dirichlet_mean) << ", angle error "
       << format_number(run.metrics.angle_distortion_mean) << "°, area distortion "
       << format_number(run.metrics.area_distortion_mean) << ", " << run.metrics.flipped_triangles
       << " flips.</p>";
  if (!run.pictures.empty()) {
    html << "<h3>Seams of the result</h3><div class=\"row views\">";
    for (size_t i = 0; i < 4 && i < run.pictures.size(); ++i) html << figure(run.pictures[i]);
    html << "</div><p>" << run.drawn_seam_edges << " seam edges (the cut's and the atlas's), length "
         << format_number(run.seam_length) << " (" << format_number(run.seam_length_normalized)
         << " √area; visible " << format_number(run.visible_seam_length)
         << " √area, each edge's length times its ambient visibility V), seen from +Z (front), −Z (back), −X (left) "
            "and +X (right), each edge coloured by V:</p>"
         << color_bar(visibility_scale(run.views)) << "<h3>Layout, texture and distortion</h3><div class=\"row panels\">";
    for (size_t i = 4; i < run.pictures.size(); ++i) html << figure(run.pictures[i]);
    html << "</div>" << color_bar(energy_scale());
  }
  html << "<h3>Charts</h3>";
  chart_table(html, run);
  html << "<h3>Area distortion per face</h3>";
  histogram(html, run);
  html << "</section>";
}

}  // namespace

std::string report_html(const Report& report) {
  std::ostringstream html;
  html << "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>texflat report: "
       << escape(fs::path(report.file).filename().string()) << "</title><style>" << kStyle << "</style></head><body><h1>"
       << escape(fs::path(report.file).filename().string()) << "</h1><p>" << report.faces << " faces, "
       << report.vertices << " vertices, " << report.components << " components, genus " << report.genus << ", "
       << report.boundary_loops << " boundary loops.</p><h2>Summary</h2>";
  summary_table(html, report);
  comparison_section(html, report);
  for (const ReportRun& run : report.runs)
    if (run.spanning_tree && run.refined) run_section(html, run);
  html << "<section><h2>Metrics</h2>" << metric_definitions_html() << "</section></body></html>\n";
  return html.str();
}

}  // namespace report
