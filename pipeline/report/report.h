#pragma once
// The distortion report (issue 7): the same model flattened (a) with only the cuts its
// topology requires and (b) with spanning-tree seams for each r, each with and without
// the length refinement, as in the paper's Fig. 4-6. Metrics follow abf/uv_metrics.h
// (uveval's definitions).
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/run.h"

namespace report {

struct ReportOptions {
  std::vector<double> radii{1.0};  // r values of the spanning-tree runs
  pipeline::RunOptions run;                  // everything else (thresholds, packing, refinement options)
  bool pictures = true;            // render the panels (PNG) of the refined spanning-tree run
  int picture_size = 800;          // pixels
  bool replace = false;            // existing report files may be replaced (--force)
};

struct ReportRun {
  std::string name;                // "topology only", "spanning tree r=1", ...
  bool spanning_tree = false;
  double r = 0.0;
  bool refined = false;
  int faces = 0, selected_nodes = 0, seam_edges = 0, charts = 0;
  double seam_length = 0, seam_length_normalized = 0;  // 3D units; / sqrt(3D area)
  double overlap_fraction = 0;     // atlas texels covered by two or more triangles / covered
  double utilization = 0;
  abf::UvMetrics metrics;
  std::vector<pipeline::StageTime> times;
  std::vector<std::string> warnings;
};

struct Report {
  std::string file;
  int faces = 0, vertices = 0, components = 0, genus = 0, boundary_loops = 0;
  double area = 0;                 // 3D surface area
  std::vector<ReportRun> runs;
  std::vector<std::string> pictures;  // file names written beside the report
};

// Runs every configuration. Throws mesh::InvalidInput for unusable input.
Report make_report(const io::Model& model, const ReportOptions& options = {});

// Throws mesh::InvalidInput when `dir` exists but is not a folder, or (without replace)
// already holds a report file: called before any work, so nothing is computed in vain.
void check_report_folder(const std::filesystem::path& dir, bool replace);

// Writes report.json, report.md, report.html (self-contained: pictures embedded) and the
// PNG panels into dir (created if needed), each file atomically.
void write_report(const io::Model& model, const ReportOptions& options, Report& report,
                  const std::filesystem::path& dir);

}  // namespace report
