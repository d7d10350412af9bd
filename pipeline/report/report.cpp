#include "pipeline/report/report.h"

#include <cmath>
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/report/render.h"
#include "pipeline/surface_counts_json.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/bake/rasterize.h"
#include "texture/io/base64.h"
#include "texture/io/safe_output.h"

namespace report {
namespace {

namespace fs = std::filesystem;

// A configuration with no curvature node selected: only what topology requires is cut.
pipeline::RunOptions topology_only(pipeline::RunOptions o) {
  o.cut.seams.select.c0_threshold = 1e-9;
  o.cut.seams.select.c00_threshold = 1e-9;
  o.cut.seams.select.cr_threshold = 1e-9;
  o.cut.seams.select.select_saddles = false;
  o.max_distortion = 0;
  return o;
}

ReportRun summarize(const std::string& name, const pipeline::RunResult& r, double area) {
  ReportRun run;
  run.name = name;
  run.faces = r.prepared.surface.num_faces();
  run.selected_nodes = r.cut.seams.selected_nodes;
  run.seam_edges = r.cut.seams.seam_edges + r.packing.added_seam_edges;
  run.seam_length = r.cut.seams.total_length + r.packing.added_seam_length;
  run.seam_length_normalized = area > 0 ? run.seam_length / std::sqrt(area) : 0.0;
  run.charts = r.packing.charts;
  run.utilization = r.packing.utilization;
  run.metrics = r.metrics;
  run.times = r.times;
  run.warnings = r.warnings;
  bake::RasterOptions raster_options;
  raster_options.width = raster_options.height = 1024;  // uveval's default resolution
  const bake::RasterResult raster = bake::rasterize(r.layout.F, r.layout.uv, raster_options);
  run.overlap_fraction =
      raster.covered_texels > 0 ? static_cast<double>(raster.overlapping_texels) / raster.covered_texels : 0.0;
  return run;
}

// Per-face L2 stretch (Sander) of the normalized map, as blue (1) to red (2 and more).
Eigen::MatrixXf stretch_colors(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, double uv_scale) {
  Eigen::MatrixXf colors(mesh.num_faces(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto d = abf::triangle_distortion(mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)),
                                            mesh.V.row(mesh.F(f, 2)), UV.row(mesh.F(f, 0)), UV.row(mesh.F(f, 1)),
                                            UV.row(mesh.F(f, 2)), uv_scale);
    const double stretch = d.s2 > 0 ? std::sqrt((1 / (d.s1 * d.s1) + 1 / (d.s2 * d.s2)) / 2) : 10.0;
    const float t = static_cast<float>(std::clamp(std::log(stretch) / std::log(2.0), 0.0, 1.0));
    colors.row(f) << t, 0.15f * (1 - t), 1 - t;
  }
  return colors;
}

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

const char* kDefinitions =
    "Metrics are those of ../shared/tools/uveval (its README): per triangle, the Jacobian J of the affine map "
    "from the 3D triangle to its UV triangle, UVs scaled by k = sqrt(sum A3 / sum |A_uv|), with singular values "
    "s1 >= s2. Angle error: mean over corners of |angle_uv - angle_3d| in degrees. Conformal: s1/s2. Area: "
    "max(s1 s2, 1/(s1 s2)). L2 stretch (Sander 2001): sqrt(sum A (1/s1^2 + 1/s2^2)/2 / sum A); Linf: max 1/s2. "
    "Symmetric Dirichlet: (s1^2 + s1^-2 + s2^2 + s2^-2)/4 (OptCuts reports 4x this). Means are 3D-area weighted, "
    "except the angle error. Flips: triangles whose orientation differs from their chart's majority. Overlap: "
    "texels (1024^2) covered by two or more UV triangles over covered texels. Seam length / sqrt(area): scale-free.";

}  // namespace

Report make_report(const io::Model& model, const ReportOptions& options) {
  Report report;
  report.file = model.source.string();
  pipeline::RunOptions base = options.run;
  base.bake = pipeline::BakeMode::none;
  const auto add_runs = [&](const std::string& name, const pipeline::RunOptions& o, bool tree, double r) {
    for (bool refine : {false, true}) {
      pipeline::RunOptions variant = o;
      variant.refine = refine;
      const pipeline::RunResult result = pipeline::run(model, variant);
      if (report.runs.empty()) {
        const auto stats = mesh::component_stats(result.prepared.topology, result.prepared.surface.F);
        report.faces = result.prepared.surface.num_faces();
        report.vertices = result.prepared.surface.num_vertices();
        report.components = static_cast<int>(stats.size());
        for (const auto& c : stats) {
          report.genus += c.genus;
          report.boundary_loops += c.boundary_loops;
        }
        report.area = mesh::face_areas(result.prepared.surface).sum();
      }
      ReportRun summary = summarize(name + (refine ? " + refine" : ""), result, report.area);
      summary.spanning_tree = tree;
      summary.r = r;
      summary.refined = refine;
      report.runs.push_back(std::move(summary));
    }
  };
  add_runs("topology only", topology_only(base), false, 0.0);
  for (double r : options.radii) {
    pipeline::RunOptions o = base;
    o.cut.seams.select.r = r;
    o.max_distortion = 0;  // the paper's seams alone
    std::ostringstream name;
    name << "spanning tree r=" << r;
    add_runs(name.str(), o, true, r);
  }
  if (base.max_distortion > 0 && !options.radii.empty()) {
    pipeline::RunOptions o = base;
    o.cut.seams.select.r = options.radii.front();
    std::ostringstream name;
    name << "spanning tree r=" << options.radii.front() << " + seams to the distortion bound";
    add_runs(name.str(), o, true, options.radii.front());
  }
  return report;
}

void check_report_folder(const fs::path& dir, bool replace) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw mesh::InvalidInput("report: " + dir.string() + ": exists and is not a folder");
  io::OutputPolicy policy;
  policy.replace = replace;
  for (const char* name : {"report.json", "report.md", "report.html"}) io::check_output(dir / name, policy, "report");
}

namespace {

// The panels of Fig. 4, each with its caption, encoded as PNG.
void render_panels(const io::Model& model, const ReportOptions& options,
                   std::vector<std::pair<std::string, std::string>>& panels, std::map<std::string, std::vector<std::uint8_t>>& png) {
  // The panels of Fig. 4: before (topology only) and after (spanning tree, first r), refined.
  for (bool tree : {false, true}) {
    pipeline::RunOptions o = tree ? options.run : topology_only(options.run);
    if (tree && !options.radii.empty()) o.cut.seams.select.r = options.radii.front();
    o.refine = true;
    o.bake = pipeline::BakeMode::checker;
    o.pack.resolution = std::min(o.pack.resolution, 1024);
    const pipeline::RunResult r = pipeline::run(model, o);
    const std::string tag = tree ? "tree" : "topology";
    RenderOptions view;
    view.width = view.height = options.picture_size;
    view.camera = frame_model(r.prepared.surface);
    Eigen::MatrixXi segments(r.cut.seams.seam_edges, 2);
    for (int i = 0; i < r.cut.seams.seam_edges; ++i) segments.row(i) = r.prepared.topology.EV.row(r.cut.seams.edges[i]);
    const auto add = [&](const std::string& name, const io::Image& image, const std::string& caption) {
      png[name] = io::encode_image(image);
      panels.push_back({name, caption});
    };
    add(tag + "_seams.png", render_with_seams(r.prepared.surface, segments, view),
        (tree ? "Seams (blue), spanning tree: " : "Seams (blue), topology only: ") +
            std::to_string(r.cut.seams.seam_edges) + " edges");
    add(tag + "_uv.png", render_uv_layout(r.layout.F, r.layout.uv, options.picture_size), "Flat parameterization");
    add(tag + "_textured.png", render_textured(r.layout_mesh, r.layout.uv, r.base_color, view),
        "Checker baked through the surface, seen on the model");
    const Eigen::MatrixXf colors = stretch_colors(r.atlas_cut.mesh, r.packing.UV, r.metrics.uv_scale);
    RenderOptions heat = view;
    heat.camera = frame_model(r.atlas_cut.mesh);
    heat.shading = Shading::kFlat;
    add(tag + "_stretch.png", render_shaded(r.atlas_cut.mesh, heat, &colors), "L2 stretch per face: blue 1, red 2 or more");
  }
}

std::string report_json(const Report& report) {
  nlohmann::json j = pipeline::surface_counts_json({.file = report.file, .vertices = report.vertices,
                                                    .faces = report.faces, .components = report.components,
                                                    .boundary_loops = report.boundary_loops, .genus = report.genus});
  j["area"] = report.area;
  j["definitions"] = kDefinitions;
  j["pictures"] = report.pictures;
  for (const ReportRun& r : report.runs) {
    nlohmann::json times = nlohmann::json::object();
    for (const auto& t : r.times) times[t.stage] = t.seconds;
    j["runs"].push_back({{"name", r.name},
                         {"spanning_tree", r.spanning_tree},
                         {"r", r.r},
                         {"refined", r.refined},
                         {"faces", r.faces},
                         {"selected_nodes", r.selected_nodes},
                         {"seam_edges", r.seam_edges},
                         {"seam_length", r.seam_length},
                         {"seam_length_normalized", r.seam_length_normalized},
                         {"charts", r.charts},
                         {"overlap_fraction", r.overlap_fraction},
                         {"utilization", r.utilization},
                         {"metrics", metrics_json(r.metrics)},
                         {"seconds", times},
                         {"warnings", r.warnings}});
  }
  return j.dump(2) + "\n";
}

std::string report_markdown(const Report& report, const std::vector<std::pair<std::string, std::string>>& panels) {
  std::ostringstream md, rows;
  rows << "| run | selected nodes | seam edges | seam / sqrt(area) | charts | flips | overlap | angle error mean / max (deg) | "
          "conformal | area distortion | L2 / Linf stretch | sym. Dirichlet | seconds |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ReportRun& r : report.runs) {
    double seconds = 0;
    for (const auto& t : r.times) seconds += t.seconds;
    const auto& m = r.metrics;
    rows << std::setprecision(4) << "| " << r.name << " | " << r.selected_nodes << " | " << r.seam_edges << " | "
         << r.seam_length_normalized << " | " << r.charts << " | " << m.flipped_triangles << " | " << r.overlap_fraction
         << " | " << m.angle_distortion_mean << " / " << m.angle_distortion_max << " | " << m.conformal_mean << " | "
         << m.area_distortion_mean << " | " << m.stretch_l2 << " / " << m.stretch_linf << " | "
         << m.symmetric_dirichlet_mean << " | " << seconds << " |\n";
  }
  md << "# texflat distortion report: " << fs::path(report.file).filename().string() << "\n\n"
     << report.faces << " faces, " << report.vertices << " vertices, " << report.components << " components, genus "
     << report.genus << ", " << report.boundary_loops << " boundary loops.\n\n"
     << rows.str() << "\n" << kDefinitions << "\n\n";
  for (const auto& [file, caption] : panels) md << "![" << caption << "](" << file << ")\n";
  return md.str();
}

std::string report_html(const Report& report, const std::vector<std::pair<std::string, std::string>>& panels,
                        std::map<std::string, std::vector<std::uint8_t>>& png) {
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>texflat report</title><style>"
          "body{font-family:sans-serif;max-width:1200px;margin:2em auto}table{border-collapse:collapse}"
          "td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}figure{display:inline-block;margin:8px;"
          "width:380px}img{width:380px}</style></head><body><h1>"
       << fs::path(report.file).filename().string() << "</h1><p>" << report.faces << " faces, genus " << report.genus
       << ", " << report.boundary_loops << " boundary loops</p><table><tr><th>run</th><th>selected</th><th>seam edges"
       << "</th><th>seam/&radic;area</th><th>charts</th><th>flips</th><th>overlap</th><th>angle mean</th><th>area"
       << "</th><th>L2 stretch</th><th>sym. Dirichlet</th></tr>";
  for (const ReportRun& r : report.runs)
    html << std::setprecision(4) << "<tr><td>" << r.name << "</td><td>" << r.selected_nodes << "</td><td>"
         << r.seam_edges << "</td><td>" << r.seam_length_normalized << "</td><td>" << r.charts << "</td><td>"
         << r.metrics.flipped_triangles << "</td><td>" << r.overlap_fraction << "</td><td>"
         << r.metrics.angle_distortion_mean << "</td><td>" << r.metrics.area_distortion_mean << "</td><td>"
         << r.metrics.stretch_l2 << "</td><td>" << r.metrics.symmetric_dirichlet_mean << "</td></tr>";
  html << "</table><p>" << kDefinitions << "</p>";
  for (const auto& [file, caption] : panels)
    html << "<figure><img alt=\"" << caption << "\" src=\"data:image/png;base64," << io::base64(png[file])
         << "\"><figcaption>" << caption << "</figcaption></figure>";
  html << "</body></html>\n";
  return html.str();
}

}  // namespace

void write_report(const io::Model& model, const ReportOptions& options, Report& report, const fs::path& dir) {
  check_report_folder(dir, options.replace);
  fs::create_directories(dir);
  io::OutputPolicy policy;
  policy.replace = options.replace;
  policy.protected_ = model.input_files;
  std::vector<std::pair<std::string, std::string>> panels;  // (file, caption)
  std::map<std::string, std::vector<std::uint8_t>> png;
  if (options.pictures) render_panels(model, options, panels, png);
  report.pictures.clear();
  for (const auto& [name, bytes] : png) {
    io::write_file_safely(dir / name, std::string(bytes.begin(), bytes.end()), policy, "report");
    report.pictures.push_back(name);
  }

  io::write_file_safely(dir / "report.json", report_json(report), policy, "report");
  io::write_file_safely(dir / "report.md", report_markdown(report, panels), policy, "report");
  io::write_file_safely(dir / "report.html", report_html(report, panels, png), policy, "report");
}

}  // namespace report
