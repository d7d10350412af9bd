#pragma once
// The one-shot pipeline: prepare -> seams -> cut -> ABF -> refine -> atlas -> bake.
// Writing is left to the caller (io::write_gltf) so a failed stage writes nothing.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "abf/uv_metrics.h"
#include "pipeline/bounded_seams.h"
#include "pipeline/failed_charts.h"
#include "pipeline/cut_surface.h"
#include "pipeline/prepare.h"
#include "pipeline/transferred_textures.h"
#include "seams/visibility/visibility.h"
#include "texture/atlas/pack_charts.h"
#include "texture/bake/bake.h"
#include "texture/io/image_io.h"
#include "texture/io/write_gltf.h"

namespace pipeline {

// transfer: the input's material textures re-baked into the atlas (pipeline/transferred_textures.h);
// without any, vertex colours when present, else the checker (with a warning).
// automatic: transfer when a material of a primitive with faces has a texture, else vertex
// colours when the model has them, else the checker; nothing in lightmap mode (uv_set > 0).
enum class BakeMode { automatic, none, checker, vertex_colors, transfer };
std::string to_string(BakeMode mode);
// BakeMode by its to_string name; throws mesh::InvalidInput naming `what` otherwise.
BakeMode parse_bake_mode(const std::string& text, const std::string& what = "--bake");

struct RunOptions {
  PrepareOptions prepare;
  CutOptions cut;                 // spanning-tree seams (always cut: skip_if_disks ignored)
  // Seams where nobody looks: the tree, the seam search and the atlas's neck cuts weigh each
  // edge's length by (epsilon + V(e))^gamma, V its ambient visibility (seams/visibility);
  // gamma 0 = the paper's plain lengths. V is measured either way (RunResult::visibility).
  visibility::HideOptions hide;
  abf::AbfOptions flatten;
  // Beyond the paper: the seams are the shortest this project finds for which the final
  // layout (after refinement) has E_d <= max_distortion, E_d the area-weighted mean of
  // s1^2 + s1^-2 + s2^2 + s2^-2 (OptCuts' measure, 4 = isometric): grown from the paper's
  // tree and pruned by a predictor (pipeline/bounded_seams.h), then checked on the real
  // layout. 0 keeps the paper's seams alone.
  double max_distortion = 4.1;
  // The refined layout's excess E_d - 4 over the predictor's to the power predictor_exponent,
  // assumed before the first real layout; each further round recalibrates it from the layout
  // just made, pruning seams when the layout is well within the bound and adding some when
  // not. The exponent fits the shared models' and bumpy spheres' first and second rounds;
  // at 1 (linear) the coarse rabbit and Suzanne miss the bound in their second round.
  double predictor_scale = 0.211;
  double predictor_exponent = 0.75;
  int max_rounds = 2;               // cut + flatten + refine passes at most (the best one within
                                    // the bound is kept)
  // The same when rounds are judged with the atlas's cuts (atlas_round_max_faces): each round
  // within the bound is followed by one that prunes what its atlas's cuts relieve, also after
  // rounds that did not meet the bound, as long as the seams change.
  int max_atlas_rounds = 4;
  // Rounds stop after this many rounds within the bound that end no shorter than the best
  // round before them (0: no such limit). The search from a round that gained nothing rarely
  // gains much more, and each round costs a search, a flattening, a refinement and a packing.
  int max_unimproved_rounds = 1;
  // While no round has met the bound, up to this many: a round calibrated on the one before
  // can still land just above it, and the charts cut for failing flatten only in the next.
  int max_rounds_unmet = 4;
  // Predictor solves of each search after the first round's (at most; the first round's
  // search has seam_search.max_predictions).
  int later_round_predictions = 60;
  // Charts of a round far above the bound are cut in two for the next round.
  FailedChartOptions failed_charts;
  BoundedSeamsOptions seam_search;  // its target_energy is set from max_distortion
  int two_starts_max_faces = 100000;  // above, the search starts from the paper's tree alone
  // A second round re-solves and refines most of the model (the refinement of a 1M-face
  // chart takes about a minute here): above this many faces, one round only.
  int second_round_max_faces = 300000;
  // There, the search aims at E_d 4 + single_round_aim (max_distortion - 4), below the 0.92 of
  // calibrated rounds: a first round's predictor has the default calibration, not the model's,
  // and misses by more.
  double single_round_aim = 0.75;
  // A round within the bound is followed by one that only shortens its seams (prunes) up to
  // this many faces: above, that round would cost more than its shorter seams are worth.
  int pruning_round_max_faces = 150000;
  // Up to this many faces each round's layout is packed as the atlas will pack it: rounds
  // compare by their seams with the atlas's cuts (at necks, where a layout overlaps itself),
  // and the next round starts from those cuts. Above, a round costs more than it saves.
  int atlas_round_max_faces = 50000;
  bool refine = true;             // length refinement after ABF
  // The refinement's options. Above pruning_round_max_faces a round within the bound is the
  // last, so its refinement only needs to reach the aim: the rounds set stop_distortion to it
  // and strategy to dogleg there.
  abf::RefineOptions refine_options;
  atlas::PackOptions pack;
  // > 0: the atlas's size is chosen for this many texels per unit of 3D length (xatlas's
  // texelsPerUnit) instead of pack.resolution: packed once at pack.resolution, then again at
  // the size that density asks for, at least 64 texels (a warning says when that binds).
  // Above max_page_resolution the charts go onto several pages of that size instead, each
  // its own images and its own copy of the materials (RunResult::pages).
  double texels_per_unit = 0.0;
  int max_page_resolution = 4096;
  BakeMode bake = BakeMode::automatic;
  // Lightmap mode (> 0): the new charts become TEXCOORD_<uv_set>; TEXCOORD_0 and the others,
  // the materials and the textures stay as they are (gltf-transform's unwrap --texcoord).
  // automatic then bakes nothing. 0: the new charts replace TEXCOORD_0.
  int uv_set = 0;
  // The paper's demonstration texture: a checker in texture space, so that distortion shows
  // on the model as cells that are not squares of equal size.
  bake::CheckerOptions checker{bake::CheckerSpace::kTexture};
  // Called at the start of each stage with its name, once per stage: prepare, seams, flatten,
  // pack, bake. "flatten" covers every cut + flatten + refine round: ABF++, the refinement and
  // the later rounds' seam searches (RunResult::times still times those apart).
  std::function<void(const std::string& stage)> on_stage;
  // The fraction done of the stage on_stage named last: it never decreases within a stage and
  // reaches 1 when the stage ends. Round k of flatten's at most R covers [(k-1)/R, k/R] (ABF++
  // the first half, refinement the second) and the fraction jumps to 1 when fewer rounds
  // suffice. One call at a time. The solvers' own callbacks (flatten.progress, ...) still get
  // their own fractions, which start again with each round.
  std::function<void(double fraction)> on_progress;
};

struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

// One cut + flatten + refine pass of the seam search.
struct SeamRound {
  double predicted = 4.0;   // the predictor's E_d of its seams
  double target = 4.0;      // the predicted E_d the search aimed at
  double layout = 4.0;      // E_d of its refined layout
  int seam_edges = 0;
  int solves = 0;           // charts ABF++ solved (the others came from the cache)
};

struct RunResult {
  PreparedSurface prepared;
  CutSurface cut;
  abf::Flattening flattening;
  visibility::EdgeVisibility visibility;  // V(e) per edge of prepared.topology
  std::vector<double> seam_factor;   // (epsilon + V)^gamma per edge; empty when hide.gamma is 0
  int paper_seam_edges = 0;          // the paper's tree alone (cut.seams holds the final seams)
  double paper_seam_length = 0.0;
  std::string seam_start;            // the search's start that won: "paper tree" or "topology"
  BoundedSeamsResult seam_search;    // the last round's (empty when max_distortion is 0)
  int added_branches = 0;            // seam branches the search added beyond the paper's tree, all rounds
  int pruned_branches = 0;           // branches it removed again (the paper's among them)
  int shortened_paths = 0;           // inner paths it re-routed shorter (seams/shorten_paths.h)
  int split_failed_charts = 0;       // charts far above the bound cut in two between rounds
  // 3D length of the seams that an earlier round's atlas cut (at necks, where a layout
  // overlapped itself) and a later round started from; packing.added_seam_length is the rest
  // of the atlas's share.
  double adopted_atlas_cut_length = 0.0;
  int predictions = 0;               // predictor solves, all rounds
  int flatten_rounds = 0;            // cut + flatten + refine passes
  std::vector<SeamRound> rounds;     // each pass, in order
  int flatten_solves = 0;            // ABF++ chart solves over all passes (charts reused: not counted)
  int reused_charts = 0;             // charts later passes took unchanged from earlier ones
  double layout_distortion = 0.0;    // E_d of the last refined (or flattened) layout before packing
  double max_distortion = 0.0;       // the bound asked for (0: none)
  bool bound_met = true;             // layout_distortion <= max_distortion (true when there is no bound)
  std::optional<abf::RefineResult> refinement;
  Eigen::MatrixXd flat_uv;           // the layout before packing, per vertex of cut.cut.mesh: the
                                     // refined one (ABF++'s without refinement), charts side by side
  atlas::PackResult packing;
  int pages = 1;                     // atlas pages (RunOptions::max_page_resolution), layout.face_page
  int atlas_resolution = 0;          // texels per side of the atlas (of each page) the packing was made for
  seams::CutMesh atlas_cut;          // cut.cut with the packer's splits; packing.UV is per vertex of it
  io::UvLayout layout;          // what write_gltf writes: model vertices split along seams
  mesh::TriMesh layout_mesh;        // the layout as a mesh (positions of its source vertices)
  BakeMode bake = BakeMode::none;    // the mode used (never automatic)
  int uv_set = 0;                    // RunOptions::uv_set: the set write_result writes the layout as
  // The first page's images (pipeline/bake_atlas.h's bake_page makes the others' on demand):
  io::Image base_color;              // the checker or vertex colours baked (empty for BakeMode::none
                                     // and transfer, whose images are in `transferred`)
  std::vector<TransferredTexture> transferred;  // BakeMode::transfer: every transferred slot
  int dilate_rings = 8;              // gutter rings of every atlas image (2 x padding, at least 4)
  bake::CheckerOptions checker;      // the checker baked (RunOptions::checker at the packing's density)
  std::vector<KeptTexture> kept_textures;       // BakeMode::transfer: texture infos left reading the old UVs
  abf::UvMetrics metrics;            // of the final atlas UVs
  std::vector<StageTime> times;
  std::vector<std::string> warnings; // repairs, fallbacks, overlaps: every weaker result
};

// Throws mesh::InvalidInput for unusable input (before any output exists).
RunResult run(const io::Model& model, const RunOptions& options = {});

// The surface's edges (#E of prepared.topology) that are seams of an atlas: `seams` and the
// interior edges whose two faces the packing put on different charts (packing.face_chart is
// per face of the cut mesh, whose faces are the surface's); `seams` alone without a packing.
std::vector<bool> atlas_seam_edges(const PreparedSurface& prepared, const std::vector<bool>& seams,
                                   const atlas::PackResult& packing);

// The stages of run up to the flat layout (prepare, seams to the bound, ABF++, refinement;
// no atlas, no bake): RunResult::flat_uv and the fields before it. `texflat flatten
// --max-distortion` is this.
RunResult flatten_to_bound(const io::Model& model, const RunOptions& options = {});

struct WriteResultOptions {
  bool keep_old_uvs = false;  // the input's TEXCOORD_n are kept as TEXCOORD_n+1
  // Baked images: PNG (8 or 16 bits per channel) or JPEG (8 bits, no alpha, quality 95).
  io::ImageFormat image_format = io::ImageFormat::kPng;
  int image_bits = 8;
  // With kPng: an opaque colour atlas baked from JPEG images only is written as JPEG too
  // (quality 95), the input's own choice for it (a PNG of a photo is several times larger);
  // an atlas baked from palette PNGs only (8 bits) as a palette PNG of their colours.
  bool jpeg_like_input = true;
  bool replace = false;       // an existing output may be replaced (--force); never the input
};

// Writes the result as glTF (io::write_gltf, atomic): the new UVs, and either the
// transferred textures (each material's slots point at the atlas images of its slots, sampled
// with the input's filters and CLAMP_TO_EDGE; factors unchanged; the old images dropped; PNG
// tagged sRGB for colour slots, linear for data slots; kept textures read the old UVs, kept as
// TEXCOORD_n+1) or the baked image as the baseColor texture of every material (and of
// primitives without one). Pages after the first (RunResult::pages) are baked here, one at a
// time, each encoded before the next is baked.
void write_result(const io::Model& model, const RunResult& result, const std::filesystem::path& out,
                  const WriteResultOptions& options = {});

}  // namespace pipeline
