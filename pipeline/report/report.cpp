#include "pipeline/report/report.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "pipeline/report/pictures.h"
#include "pipeline/report/run_stats.h"
#include "pipeline/uv_layout.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/topology.h"
#include "texture/bake/rasterize.h"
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

// The run's figures as every printer has them (pipeline::summarize), plus the atlas's overlap
// (each page's faces on their own, as uveval counts them).
ReportRun summarize(const std::string& name, const io::Model& model, const pipeline::RunResult& r) {
  ReportRun run;
  static_cast<pipeline::RunSummary&>(run) = pipeline::summarize(model, r);
  run.name = name;
  bake::RasterOptions raster_options;
  raster_options.width = raster_options.height = 1024;  // uveval's default resolution
  long long covered = 0, overlapping = 0;
  for (int page = 0; page < r.pages; ++page) {
    const std::vector<int> on_page = pipeline::page_faces(r.layout, page);
    const Eigen::MatrixXi faces = r.layout.F(on_page, Eigen::all);
    const bake::RasterResult raster = bake::rasterize(faces, r.layout.uv, raster_options);
    covered += raster.covered_texels;
    overlapping += raster.overlapping_texels;
  }
  run.overlap_fraction = covered > 0 ? static_cast<double>(overlapping) / covered : 0.0;
  return run;
}

// The name's file-name prefix: "r1", "r0_5".
std::string radius_tag(double r) {
  std::string tag(1, 'r');
  tag += format_number(r);
  std::replace(tag.begin(), tag.end(), '.', '_');
  return tag;
}

void set_surface_counts(const pipeline::RunResult& result, Report& report) {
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

// Adds the runs of one configuration, without and with the refinement, each analysed (and
// pictured) while its result exists. The refined topology-only result is kept until the first
// refined tree is made, for the before/after pictures of both.
struct ConfigRuns {
  const io::Model& model;
  const ReportOptions& options;
  Report& report;
  std::optional<pipeline::RunResult> before;
  bool compared = false;

  void add(const std::string& name, const std::string& short_name, const std::string& tag,
           const pipeline::RunOptions& o, double r, bool bounded, bool unrefined_too = true) {
    for (bool refine : {false, true}) {
      if (!refine && !unrefined_too) continue;
      pipeline::RunOptions variant = o;
      variant.refine = refine;
      pipeline::RunResult result = pipeline::run(model, variant);
      if (report.runs.empty()) set_surface_counts(result, report);
      ReportRun run = summarize(name + (refine ? " + refine" : ""), model, result);
      run.tag = refine ? tag : tag + "_unrefined";
      run.short_name = short_name + (refine ? ", refined" : "");
      run.spanning_tree = !tag.empty() && tag != "topology";
      run.bounded = bounded;
      run.r = r;
      run.refined = refine;
      run.views = variant.hide.visibility.views;
      analyse(result, run);
      report.runs.push_back(std::move(run));
      if (refine && tag == "topology" && options.pictures) before = std::move(result);
    }
  }

  void analyse(const pipeline::RunResult& result, ReportRun& run) {
    const abf::FaceDistortions faces = abf::face_distortions(result.atlas_cut.mesh, result.packing.UV, /*v_up=*/false);
    const std::vector<int> seams = result_seam_edges(result);
    add_chart_statistics(result, faces, seams, run);
    if (!options.pictures || !run.refined) return;
    const RunPictureInput in{&result, &faces, &seams, options.picture_size};
    if (run.spanning_tree) run.pictures = run_pictures(in, run);
    if (!run.spanning_tree || compared || !before) return;
    const abf::FaceDistortions before_faces =
        abf::face_distortions(before->atlas_cut.mesh, before->packing.UV, /*v_up=*/false);
    const RunPictureInput before_in{&*before, &before_faces, nullptr, options.picture_size};
    const auto before_run = std::find_if(report.runs.begin(), report.runs.end(),
                                         [](const ReportRun& r) { return r.tag == "topology"; });
    report.comparison = comparison_pictures(before_in, *before_run, in, run);
    compared = true;
    before.reset();
  }
};

}  // namespace

Report make_report(const io::Model& model, const ReportOptions& options) {
  Report report;
  report.file = model.source.string();
  pipeline::RunOptions base = options.run;
  base.bake = pipeline::BakeMode::none;
  ConfigRuns runs{model, options, report, std::nullopt};
  runs.add("topology only", "topology", "topology", topology_only(base), 0.0, false);
  for (double r : options.radii) {
    pipeline::RunOptions o = base;
    o.cut.seams.select.r = r;
    o.max_distortion = 0;  // the paper's seams alone
    runs.add("spanning tree r=" + format_number(r), "r=" + format_number(r), radius_tag(r), o, r, false);
  }
  if (base.max_distortion > 0 && !options.radii.empty()) {
    pipeline::RunOptions o = base;
    o.cut.seams.select.r = options.radii.front();
    const std::string bound = "E_d ≤ " + format_number(base.max_distortion);
    const std::string name = "spanning tree r=" + format_number(options.radii.front()) + " + seams to " + bound;
    // Hidden seams are shown beside the same run with plain lengths: before and after hiding.
    const bool hidden = base.hide.gamma > 0;
    if (hidden) {
      pipeline::RunOptions plain = o;
      plain.hide.gamma = 0;
      runs.add(name + ", plain lengths", bound + ", plain", "bounded_plain", plain, options.radii.front(), true,
               /*unrefined_too=*/false);
    }
    runs.add(name + (hidden ? ", hidden (--hide-seams " + format_number(base.hide.gamma) + ")" : ""),
             bound + (hidden ? ", hidden" : ""), "bounded", o, options.radii.front(), true);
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

void write_report(const io::Model& model, const ReportOptions& options, Report& report, const fs::path& dir) {
  check_report_folder(dir, options.replace);
  fs::create_directories(dir);
  io::OutputPolicy policy;
  policy.replace = options.replace;
  policy.protected_ = model.input_files;
  report.pictures.clear();
  const auto write_pictures = [&](const std::vector<Picture>& pictures) {
    for (const Picture& p : pictures) {
      io::write_file_safely(dir / p.file, std::string(p.png.begin(), p.png.end()), policy, "report");
      report.pictures.push_back(p.file);
    }
  };
  write_pictures(report.comparison);
  for (const ReportRun& run : report.runs) write_pictures(run.pictures);
  io::write_file_safely(dir / "report.json", report_json(report), policy, "report");
  io::write_file_safely(dir / "report.md", report_markdown(report), policy, "report");
  io::write_file_safely(dir / "report.html", report_html(report), policy, "report");
}

}  // namespace report
