#include "pipeline/cli/cli_flags.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "pipeline/report/report.h"
#include "seams/mesh/errors.h"

namespace cli {
namespace {

using pipeline::parse_bake_mode;

visibility::ViewSet parse_views(const std::string& text) {
  for (visibility::ViewSet views : {visibility::ViewSet::all, visibility::ViewSet::upright, visibility::ViewSet::front})
    if (visibility::to_string(views) == text) return views;
  throw mesh::InvalidInput("--views: '" + text + "' is not a view set");
}

visibility::Axis parse_axis(const std::string& text) {
  for (visibility::Axis axis : {visibility::Axis::x, visibility::Axis::y, visibility::Axis::z})
    if (visibility::to_string(axis) == text) return axis;
  throw mesh::InvalidInput("--up: '" + text + "' is not an axis");
}

}  // namespace

void SeamFlags::add(CLI::App* cmd) {
  cmd->add_option("--r", r, "Region radius magnitude r of Cr (paper section 2); 0 gives C0")->check(CLI::NonNegativeNumber);
  cmd->add_option("--c0", c0, "Threshold C~0: nodes with C0 below it are selected")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--c00", c00, "Threshold C~00 > C~0: nodes between the two are tested with Cr")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--cr", cr, "Threshold C~r on the region curvature")->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--saddles", saddles, "Also select saddle nodes with C0 > 1/C~0 (not in the paper)");
  cmd->add_flag("--reference", reference, "Use the paper's literal all-pairs Dijkstra + Kruskal (slow)");
}

seams::SeamOptions SeamFlags::options() const {
  if (c00 <= c0) throw mesh::InvalidInput("--c00 must be greater than --c0");
  seams::SeamOptions o;
  o.select.r = r;
  o.select.c0_threshold = c0;
  o.select.c00_threshold = c00;
  o.select.cr_threshold = cr;
  o.select.select_saddles = saddles;
  o.reference_algorithm = reference;
  return o;
}

void check_max_distortion(double bound) {
  if (bound > 0 && bound <= 4.0)
    throw mesh::InvalidInput("--max-distortion: " + std::to_string(bound) + " is not above 4 (isometry); 0 turns the bound off");
}

void HideFlags::add(CLI::App* cmd) {
  cmd->add_option("--hide-seams", hide.gamma,
                  "Seams where nobody looks: weigh each edge's length by (0.05 + V)^G, V its ambient "
                  "visibility (tree, seam search, atlas neck cuts); 0: plain lengths")
      ->check(CLI::Range(0.0, 16.0))
      ->capture_default_str();
  cmd->add_option("--views", views,
                  "Directions visibility counts: all (the sphere), upright (the hemisphere above, --up) or "
                  "front (60 degrees around the front: +Z for --up y, -Y for z, +Y for x)")
      ->check(CLI::IsMember({"all", "upright", "front"}))
      ->capture_default_str();
  cmd->add_option("--up", up, "The model's up axis for --views (glTF: y)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
}

visibility::HideOptions HideFlags::options() const {
  visibility::HideOptions o = hide;
  o.visibility.views = parse_views(views);
  o.visibility.up = parse_axis(up);
  return o;
}

void RunFlags::add(CLI::App* cmd) {
  const size_t before = cmd->get_options().size();
  cmd->add_option("--resolution", run.pack.resolution, "Atlas size in texels")->check(CLI::Range(64, 16384))->capture_default_str();
  cmd->add_option("--texels-per-unit", run.texels_per_unit,
                  "Atlas size for this many texels per unit of 3D length instead of --resolution (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-page-resolution", run.max_page_resolution,
                  "With --texels-per-unit: a larger atlas is split into pages of this size (images and materials per page)")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  cmd->add_option("--padding", run.pack.padding, "Texels between charts")->check(CLI::Range(0, 64))->capture_default_str();
  cmd->add_option("--max-splits", run.pack.max_splits, "Atlas: neck cuts tried at most for utilization (0: one chart per component)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--target-utilization", run.pack.target_utilization, "Atlas: cut charts at necks while utilization is below this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--max-distortion", run.max_distortion,
                  "Seams: the shortest found with the final E_d (4 = isometric) at most this; 0: the paper's tree alone")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  hide.add(cmd);
  cmd->add_option("--bake", bake,
                  "auto (transfer when a material has a texture, else vertex-colors when present, else checker), "
                  "checker, vertex-colors, transfer (the input's textures onto the new UVs) or none")
      ->check(CLI::IsMember({"auto", "checker", "vertex-colors", "transfer", "none"}))
      ->capture_default_str();
  cmd->add_option("--uv-set", run.uv_set,
                  "Lightmap mode: write the new charts as TEXCOORD_N, keeping the other sets, materials and "
                  "textures as they are (bakes nothing unless --bake asks); 0: the new charts replace TEXCOORD_0")
      ->check(CLI::Range(0, 7))
      ->capture_default_str();
  cmd->add_flag("--keep-old-uvs", write.keep_old_uvs, "Keep the input's TEXCOORD_n as TEXCOORD_n+1");
  cmd->add_option("--texture-format", texture_format,
                  "Baked images: auto (PNG; JPEG for opaque colour atlases baked from JPEGs, a palette PNG for atlases baked from palette PNGs), png or jpeg")
      ->check(CLI::IsMember({"auto", "png", "jpeg"}))
      ->capture_default_str();
  cmd->add_option("--texture-bits", write.image_bits, "PNG bits per channel: 8 or 16")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  cmd->add_flag("--no-refine", no_refine, "Skip the length refinement after ABF");
  cmd->add_option("--length-weight", run.refine_options.length_weight, "Refinement: 1 = lengths only, 0 = angles only")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  seams.add(cmd);
  const std::vector<CLI::Option*> all = cmd->get_options();
  options_.assign(all.begin() + static_cast<std::ptrdiff_t>(before), all.end());
}

std::string RunFlags::values_text() const {
  std::string text;
  for (const CLI::Option* o : options_) {
    std::string value = o->get_default_str();
    if (o->count() > 0) {
      value.clear();
      for (const std::string& r : o->results()) value += (value.empty() ? "" : ",") + r;
    }
    text += (text.empty() ? "" : " ") + o->get_name() + "=" + value;
  }
  return text;
}

pipeline::RunOptions RunFlags::run_options() const {
  pipeline::RunOptions o = run;
  o.cut.seams = seams.options();
  check_max_distortion(o.max_distortion);
  o.refine = !no_refine;
  o.bake = parse_bake_mode(bake);
  o.hide = hide.options();
  if (o.uv_set > 0 && write.keep_old_uvs)
    throw mesh::InvalidInput("--uv-set keeps every TEXCOORD set in place; --keep-old-uvs cannot be combined with it");
  return o;
}

pipeline::WriteResultOptions RunFlags::write_options() const {
  pipeline::WriteResultOptions o = write;
  o.image_format = texture_format == "jpeg" ? io::ImageFormat::kJpeg : io::ImageFormat::kPng;
  o.jpeg_like_input = texture_format == "auto";
  return o;
}

void ProgressFlags::add(CLI::App* cmd, const std::string& quiet_help) {
  cmd->add_option("--progress", mode, "Progress bars on stderr: auto (when it is a terminal), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  cmd->add_flag("-q,--quiet", quiet, quiet_help);
}

std::unique_ptr<Progress> ProgressFlags::make() const {
  ProgressOptions options;
  options.enabled = progress_enabled(quiet ? ProgressMode::never : parse_progress_mode(mode), isatty(2));
  return std::make_unique<Progress>(std::cerr, options);
}

void show_progress(Progress& progress, pipeline::RunOptions& options) {
  if (!progress.enabled()) return;
  options.on_stage = [&progress](const std::string& stage) { progress.start(stage); };
  options.on_progress = [&progress](double fraction) { progress.update(fraction); };
}

report::Report report_with_progress(Progress& progress, const io::Model& model, report::ReportOptions options,
                                    const std::filesystem::path& dir) {
  show_progress(progress, options.run);
  if (progress.enabled()) {
    auto runs = std::make_shared<int>(0);
    options.run.on_stage = [&progress, runs](const std::string& stage) {
      if (stage == "prepare") progress.message("report run " + std::to_string(++*runs));
      progress.start(stage);
    };
  }
  report::Report report = report::make_report(model, options);
  options.run.on_stage = {};
  options.run.on_progress = {};
  progress.start("write");  // the pictures were rendered with their runs
  report::write_report(model, options, report, dir);
  progress.finish();
  return report;
}

}  // namespace cli
