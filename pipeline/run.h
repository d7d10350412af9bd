#pragma once
// The one-shot pipeline: prepare -> seams -> cut -> ABF -> refine -> atlas -> bake.
// Writing is left to the caller (texture::write_gltf) so a failed stage writes nothing.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "abf/uv_metrics.h"
#include "pipeline/cut_surface.h"
#include "pipeline/prepare.h"
#include "pipeline/transferred_textures.h"
#include "texture/bake.h"
#include "texture/image_io.h"
#include "texture/pack_charts.h"
#include "texture/write_gltf.h"

namespace pipeline {

// transfer: the input's material textures re-baked into the atlas (pipeline/transferred_textures.h);
// without any, vertex colours when present, else the checker (with a warning).
enum class BakeMode { none, checker, vertex_colors, transfer };
std::string to_string(BakeMode mode);

struct RunOptions {
  PrepareOptions prepare;
  CutOptions cut;                 // spanning-tree seams (always cut: skip_if_disks ignored)
  abf::AbfOptions flatten;
  // Beyond the paper: while the flattened model's mean area distortion (uveval's
  // areaDistortionMean) exceeds this, the vertices where it peaks join the seam terminals and
  // the model is cut and flattened again. 0 keeps the paper's seams alone.
  double target_area_distortion = 1.25;
  int max_added_terminals = 48;     // at most this many such terminals in all
  bool refine = true;             // length refinement after ABF
  abf::RefineOptions refine_options;
  texture::PackOptions pack;
  BakeMode bake = BakeMode::checker;
  // The paper's demonstration texture: a checker in texture space, so that distortion shows
  // on the model as cells that are not squares of equal size.
  texture::CheckerOptions checker{texture::CheckerSpace::kTexture};
  // Called at the start of each stage with its name; the long stages also pass their own
  // fraction done through their options' callbacks.
  std::function<void(const std::string& stage)> on_stage;
};

struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

struct RunResult {
  PreparedSurface prepared;
  CutSurface cut;
  abf::Flattening flattening;
  std::vector<int> added_terminals;  // surface vertices added for distortion (in order)
  int flatten_rounds = 0;            // cut + flatten passes
  int reused_charts = 0;             // charts later passes took unchanged from earlier ones
  std::optional<abf::RefineResult> refinement;
  texture::PackResult packing;
  seams::CutMesh atlas_cut;          // cut.cut with the packer's splits; packing.UV is per vertex of it
  texture::UvLayout layout;          // what write_gltf writes: model vertices split along seams
  seams::TriMesh layout_mesh;        // the layout as a mesh (positions of its source vertices)
  texture::Image base_color;         // baked baseColor (empty for BakeMode::none; for transfer the
                                     // transferred baseColor, empty when no material has one)
  std::vector<TransferredTexture> transferred;  // BakeMode::transfer: every transferred slot
  abf::UvMetrics metrics;            // of the final atlas UVs
  std::vector<StageTime> times;
  std::vector<std::string> warnings; // repairs, fallbacks, overlaps: every weaker result
};

// Throws seams::InvalidInput for unusable input (before any output exists).
RunResult run(const texture::Model& model, const RunOptions& options = {});

struct WriteResultOptions {
  bool keep_old_uvs = false;  // the input's TEXCOORD_n are kept as TEXCOORD_n+1
  // Baked images: PNG (8 or 16 bits per channel) or JPEG (8 bits, no alpha, quality 95).
  texture::ImageFormat image_format = texture::ImageFormat::kPng;
  int image_bits = 8;
};

// Writes the result as glTF (texture::write_gltf, atomic): the new UVs, and either the
// transferred textures (each material's slots point at the atlas images of its slots; factors
// unchanged; the old images dropped; PNG tagged sRGB for colour slots, linear for data slots)
// or the baked image as the baseColor texture of every material (and of primitives without one).
void write_result(const texture::Model& model, const RunResult& result, const std::filesystem::path& out,
                  const WriteResultOptions& options = {});

}  // namespace pipeline
