#pragma once
// Seams to a predicted distortion bound: from a starting cut (the paper's spanning tree),
// branches are added where they remove the most predicted distortion per unit of length
// and removed again where the bound does not need them, all judged by
// abf::DistortionPredictor (one Poisson solve per trial, no ABF++).
#include <string>
#include <vector>

#include "abf/predict_distortion.h"
#include "pipeline/prepare.h"

namespace pipeline {

struct BoundedSeamsOptions {
  double target_energy = 4.2;   // predicted E_d to reach (area-weighted mean, 4 = isometric)
  int max_added_branches = 1024;  // growth stops after this many branches
  // Predictor solves in all (each a numeric factorization, whose cost grows with the mesh):
  // at most max_predictions, and at most prediction_budget / faces (at least min_predictions),
  // so that on large meshes the search stays a share of the whole command's time (the
  // re-routing of the seams, last, is what a smaller budget loses first).
  int max_predictions = 150;
  double prediction_budget = 2e7;
  int min_predictions = 8;
  bool prune = true;            // remove branches the target does not need
  // Pruning stops after this many branches in a row were refused alone.
  int max_refused_prunes = 16;
  // #E multipliers of the edges' lengths in the paths' and branches' costs
  // (seams::SeamOptions::edge_factor); empty = plain lengths.
  std::vector<double> edge_factor;
  // Shorten: re-route the inner paths of the result by key-path exchange (seams/shorten_paths.h),
  // kept where the prediction stays within the target.
  bool shorten = true;
  // Re-routings of every path at once, each grown and pruned to the target again and kept when
  // shorter, before the exchanges in groups; at most this many.
  int regrow_rounds = 3;
  // #V: vertices the shortening keeps on the cut (the paper's high-curvature nodes S'); empty = none.
  std::vector<bool> kept_vertices;
};

enum class BoundedSeamsStatus {
  reached,            // predicted E_d <= target
  branch_cap,         // max_added_branches reached above the target
  prediction_cap,     // max_predictions reached above the target
  no_candidate,       // no vertex left to cut towards
};
std::string to_string(BoundedSeamsStatus status);

struct BoundedSeamsResult {
  std::vector<bool> is_seam_edge;   // #E of prepared.topology; never boundary edges
  double predicted_energy = 4.0;    // of is_seam_edge
  double start_energy = 4.0;        // of the starting seams
  double target_energy = 4.0;       // options.target_energy
  int added_branches = 0;
  int pruned_branches = 0;
  int shortened_paths = 0;          // key paths re-routed shorter (seams/shorten_paths.h)
  int predictions = 0;              // predictor solves of this call
  BoundedSeamsStatus status = BoundedSeamsStatus::reached;
};

// start: #E seam edges to begin from (they must cut every component into disks: the
// result keeps every cycle and boundary connection of it and only adds or removes leaf
// branches, so it cuts into disks too).
BoundedSeamsResult bounded_seams(const PreparedSurface& prepared, const std::vector<bool>& start,
                                 abf::DistortionPredictor& predictor, const BoundedSeamsOptions& options = {});

}  // namespace pipeline
