#pragma once
// The report's pictures of one run, rendered from that run's result, with captions computed
// from the same numbers as its table row.
#include <string>
#include <vector>

#include "abf/uv_metrics.h"
#include "pipeline/report/report.h"
#include "pipeline/run.h"

namespace report {

// A number as the report prints it: 4 significant digits.
std::string format_number(double value);

struct RunPictureInput {
  const pipeline::RunResult* result = nullptr;
  const abf::FaceDistortions* faces = nullptr;  // of result->atlas_cut.mesh and packing.UV
  const std::vector<int>* seam_edges = nullptr;  // result_seam_edges(*result)
  int size = 300;                                // pixels of the layout, textured and heat map
};

// The seams from the front, back, left and right, the flat layout with the checker, the
// checker on the model, the per-face E_d heat map. Sets run.drawn_seam_edges.
std::vector<Picture> run_pictures(const RunPictureInput& in, ReportRun& run);

// The paper's before/after: per-face angle error and area distortion of `before` (the cuts
// topology needs) and `after` (the paper's seams), in that order: angle before, angle after,
// area before, area after.
std::vector<Picture> comparison_pictures(const RunPictureInput& before, const ReportRun& before_run,
                                         const RunPictureInput& after, const ReportRun& after_run);

}  // namespace report
