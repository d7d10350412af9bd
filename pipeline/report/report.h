#pragma once
// The distortion report (issues 7, 21): the same model flattened (a) with only the cuts its
// topology requires and (b) with spanning-tree seams for each r, each with and without
// the length refinement, as in the paper's Fig. 4-6, and (c) with the seams to the
// distortion bound (RunOptions::max_distortion). Metrics follow abf/uv_metrics.h. Every
// number and picture of a run comes from that one run: the pictures show the seams of the
// written result (the paper's or the bound's seams plus the atlas's cuts).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/run.h"
#include "pipeline/summary.h"

namespace report {

struct ReportOptions {
  std::vector<double> radii{1.0};  // r values of the spanning-tree runs
  pipeline::RunOptions run;        // everything else (thresholds, packing, refinement options)
  bool pictures = true;            // render the panels (PNG) of the refined runs
  int picture_size = 300;          // pixels of a flat layout, textured model or heat map; the
                                   // four seam views are 3/4 of it
  bool replace = false;            // existing report files may be replaced (--force)
};

// One chart of a run's atlas (PackResult::face_chart).
struct ChartRow {
  int chart = 0;
  int faces = 0;
  double area_share = 0;      // its 3D area / the surface's
  double distortion = 4;      // E_d: area-weighted mean of s1^2 + s1^-2 + s2^2 + s2^-2 (4 = isometric)
  double angle_error = 0;     // mean over its corners, degrees
  double seam_length = 0;     // 3D length of its boundary that is a seam (a seam between two
                              // sides of this chart counts twice): the rows sum to twice the run's
};

// Faces by area distortion max(s1 s2, 1/(s1 s2)): faces with lower <= value < upper.
struct HistogramBin {
  double lower = 1, upper = 1;  // upper is infinity for the last bin
  int faces = 0;
};

struct Picture {
  std::string file;      // e.g. "r1_front.png"
  std::string caption;   // with the numbers (report.json, the image's alt text)
  std::string label;     // shown under the image instead, when the row has one caption ("front")
  std::vector<std::uint8_t> png;
};

// One run: its figures as every printer has them (pipeline::summarize), and the report's own.
struct ReportRun : pipeline::RunSummary {
  std::string name;                // "topology only", "spanning tree r=1", ...
  std::string short_name;          // "r=1, refined": report.md's row
  std::string tag;                 // file-name prefix of its pictures: "topology", "r1", "bounded"
  bool spanning_tree = false;
  bool bounded = false;            // the seams to the distortion bound
  double r = 0.0;
  bool refined = false;
  double overlap_fraction = 0;     // atlas texels covered by two or more triangles / covered
  std::vector<ChartRow> chart_rows;        // every chart, in chart order
  std::vector<HistogramBin> area_histogram;
  int unevaluated_faces = 0;               // degenerate or zero-area in UV: in no bin
  int drawn_seam_edges = 0;                // edges the seam pictures draw (= seam_edges)
  visibility::ViewSet views = visibility::ViewSet::all;  // the directions its visibility V counts
  std::vector<Picture> pictures;           // refined spanning-tree runs: seams from four views,
                                           // flat layout, textured model, E_d heat map
};

struct Report {
  std::string file;
  int faces = 0, vertices = 0, components = 0, genus = 0, boundary_loops = 0;
  double area = 0;                 // 3D surface area
  std::vector<ReportRun> runs;
  std::vector<Picture> comparison; // angle and area error per face without and with the seams
  std::vector<std::string> pictures;  // file names written beside the report
};

// Runs every configuration (and renders its pictures when options.pictures). Throws
// mesh::InvalidInput for unusable input.
Report make_report(const io::Model& model, const ReportOptions& options = {});

// Throws mesh::InvalidInput when `dir` exists but is not a folder, or (without replace)
// already holds a report file: called before any work, so nothing is computed in vain.
void check_report_folder(const std::filesystem::path& dir, bool replace);

// Writes report.json, report.md, report.html (self-contained: pictures embedded) and the
// PNG panels into dir (created if needed), each file atomically.
void write_report(const io::Model& model, const ReportOptions& options, Report& report,
                  const std::filesystem::path& dir);

// The documents alone (write_report writes them).
std::string report_json(const Report& report);
std::string report_markdown(const Report& report);
std::string report_html(const Report& report);

}  // namespace report
