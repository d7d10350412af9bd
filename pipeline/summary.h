#pragma once
// The figures of one finished run that every printer shows (texflat run's text and --json,
// texflat batch's table and --json): built in one place so that they agree. The seams are
// the final ones, the seam search's plus the atlas's neck and overlap cuts, as the written
// model has them.
#include <string>
#include <vector>

#include "pipeline/run.h"

namespace pipeline {

struct RunSummary {
  std::string file;                  // the model's source ("<stdin>" for a stream)
  int faces = 0, selected_nodes = 0;
  int seam_edges = 0;                // search's seams + atlas cuts: the edges the output splits
  double seam_length = 0.0;          // 3D units, atlas cuts included
  double seam_length_normalized = 0.0;  // seam_length / sqrt(3D surface area)
  double visible_seam_length = 0.0;  // sum over those seam edges of 3D length x V(e), / sqrt(area)
  double neck_cut_length = 0.0;      // the atlas's share of seam_length (its cuts that rounds
                                     // started from among them)
  int atlas_cut_edges = 0;           // the atlas's share of seam_edges
  int paper_seam_edges = 0;          // the paper's tree alone
  double max_distortion = 0.0;       // the bound asked for (0: none)
  double E_d = 0.0;                  // of the final atlas: 4 x the symmetric Dirichlet mean
  double predicted_E_d = 0.0, layout_E_d = 0.0;
  bool bound_met = true;
  int charts = 0, neck_pieces = 0, overlap_pieces = 0, uv_float_repairs = 0;
  int added_branches = 0, pruned_branches = 0, shortened_paths = 0, predictions = 0, split_failed_charts = 0;
  int flatten_rounds = 0, flatten_solves = 0, reused_charts = 0;
  std::string seam_start;
  std::vector<SeamRound> rounds;
  std::string method;                // "abf" or "lscm": what ABF++ used
  BakeMode bake = BakeMode::none;
  std::vector<std::string> transferred_slots;  // BakeMode::transfer: e.g. "baseColorTexture"
  abf::UvMetrics metrics;            // of the final atlas
  double utilization = 0.0;           // over all pages
  int pages = 1;                      // atlas pages, each atlas_resolution^2 texels
  int atlas_resolution = 0;
  std::vector<StageTime> times;      // the run's stages, in order
  std::vector<std::string> warnings;
};

RunSummary summarize(const io::Model& model, const RunResult& r);

}  // namespace pipeline
