#include "pipeline/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pipeline/uv_layout.h"
#include "seams/geometry.h"
#include "texture/bake.h"
#include "texture/dilate.h"
#include "texture/rasterize.h"

namespace pipeline {
namespace {

class StageClock {
 public:
  StageClock(RunResult& result, const RunOptions& options) : result_(result), options_(options) {}
  void start(const std::string& stage) {
    stop();
    stage_ = stage;
    begin_ = std::chrono::steady_clock::now();
    if (options_.on_stage) options_.on_stage(stage);
  }
  void stop() {
    if (stage_.empty()) return;
    result_.times.push_back({stage_, std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count()});
    stage_.clear();
  }

 private:
  RunResult& result_;
  const RunOptions& options_;
  std::string stage_;
  std::chrono::steady_clock::time_point begin_;
};

seams::TriMesh mesh_of_layout(const texture::Model& model, const texture::UvLayout& layout) {
  seams::TriMesh m;
  m.V.resize(layout.source_vertex.size(), 3);
  for (int i = 0; i < layout.source_vertex.size(); ++i) m.V.row(i) = model.mesh.V.row(layout.source_vertex(i));
  if (model.mesh.C.rows() == model.mesh.V.rows()) {
    m.C.resize(layout.source_vertex.size(), model.mesh.C.cols());
    for (int i = 0; i < layout.source_vertex.size(); ++i) m.C.row(i) = model.mesh.C.row(layout.source_vertex(i));
  }
  m.F = layout.F;
  m.face_primitive = layout.face_primitive;
  return m;
}

// Surface vertices where the flattening's area distortion peaks: local maxima over the
// one-ring of the area-weighted |log(s1 s2)| of their faces, highest first, at most `count`.
std::vector<int> distortion_peaks(const PreparedSurface& prepared, const seams::CutMesh& cut, const Eigen::MatrixXd& UV,
                                  const std::vector<bool>& taken, int count) {
  const seams::TriMesh& m = cut.mesh;
  const double k = abf::uv_metrics(m, UV).uv_scale;
  const int nv = prepared.surface.num_vertices();
  std::vector<double> sum(nv, 0.0), weight(nv, 0.0);
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    if (seams::is_degenerate_triangle(p0, p1, p2)) continue;
    const auto d = abf::triangle_distortion(p0, p1, p2, UV.row(m.F(f, 0)), UV.row(m.F(f, 1)), UV.row(m.F(f, 2)), k);
    const double j = d.s1 * d.s2;
    if (!(j > 0) || !std::isfinite(j)) continue;
    const double a = seams::triangle_area(p0, p1, p2);
    for (int c = 0; c < 3; ++c) {
      const int v = cut.to_original_vertex(m.F(f, c));
      sum[v] += a * std::abs(std::log(j));
      weight[v] += a;
    }
  }
  std::vector<double> value(nv, 0.0);
  for (int v = 0; v < nv; ++v) value[v] = weight[v] > 0 ? sum[v] / weight[v] : 0.0;
  std::vector<std::pair<double, int>> peaks;
  for (int v = 0; v < nv; ++v) {
    if (taken[v] || prepared.topology.boundary_vertex[v] || prepared.topology.vertex_corner(v) < 0) continue;
    bool is_max = value[v] > 0;
    for (int u : seams::one_ring_vertices(prepared.topology, prepared.surface.F, v))
      is_max = is_max && (value[v] > value[u] || (value[v] == value[u] && v < u));
    if (is_max) peaks.push_back({-value[v], v});
  }
  std::sort(peaks.begin(), peaks.end());
  std::vector<int> out;
  for (size_t i = 0; i < peaks.size() && static_cast<int>(i) < count; ++i) out.push_back(peaks[i].second);
  return out;
}

}  // namespace

std::string to_string(BakeMode mode) {
  switch (mode) {
    case BakeMode::none: return "none";
    case BakeMode::checker: return "checker";
    case BakeMode::vertex_colors: return "vertex-colors";
    case BakeMode::transfer: return "transfer";
  }
  return "unknown";
}

RunResult run(const texture::Model& model, const RunOptions& options) {
  RunResult r;
  StageClock clock(r, options);
  clock.start("prepare");
  r.prepared = prepare_surface(model, options.prepare);
  for (const auto& line : r.prepared.repairs.lines()) r.warnings.push_back("repair: " + line);

  clock.start("seams");
  CutOptions cut_options = options.cut;
  cut_options.skip_if_disks = false;
  r.cut = cut_surface(r.prepared, cut_options);

  clock.start("flatten");
  abf::ChartCache charts;  // each round re-solves only the charts its new seams changed
  r.flattening = abf::flatten(r.cut.cut.mesh, options.flatten, &charts);
  r.flatten_rounds = 1;
  std::vector<bool> taken(r.prepared.surface.num_vertices(), false);
  for (int v = 0; v < r.prepared.surface.num_vertices(); ++v) taken[v] = r.cut.seams.selection.selected[v];
  while (options.target_area_distortion > 0 &&
         static_cast<int>(r.added_terminals.size()) < options.max_added_terminals &&
         abf::uv_metrics(r.cut.cut.mesh, r.flattening.UV).area_distortion_mean > options.target_area_distortion) {
    // One peak, then twice as many each round, so that large models need few rounds.
    const int count = std::min(1 + static_cast<int>(r.added_terminals.size()),
                               options.max_added_terminals - static_cast<int>(r.added_terminals.size()));
    const std::vector<int> peaks = distortion_peaks(r.prepared, r.cut.cut, r.flattening.UV, taken, count);
    if (peaks.empty()) break;
    for (int v : peaks) {
      taken[v] = true;
      r.added_terminals.push_back(v);
    }
    cut_options.seams.extra_terminals = r.added_terminals;
    r.cut = cut_surface(r.prepared, cut_options);
    r.flattening = abf::flatten(r.cut.cut.mesh, options.flatten, &charts);
    r.reused_charts += r.flattening.reused_charts;
    ++r.flatten_rounds;
  }
  for (const auto& w : r.flattening.warnings) r.warnings.push_back("flatten: " + w);
  Eigen::MatrixXd uv = r.flattening.UV;

  if (options.refine) {
    clock.start("refine");
    r.refinement = abf::refine_lengths(r.cut.cut.mesh, uv, options.refine_options, r.flattening.vertex_rank);
    for (const auto& w : r.refinement->warnings) r.warnings.push_back("refine: " + w);
    uv = r.refinement->UV;
  }

  clock.start("pack");
  r.packing = texture::pack_charts(r.cut.cut.mesh, uv, options.pack);
  r.atlas_cut = atlas_cut(r.cut.cut, r.packing);
  r.layout = uv_layout(model, r.prepared, r.atlas_cut, r.packing.UV);
  r.layout_mesh = mesh_of_layout(model, r.layout);
  r.metrics = abf::uv_metrics(r.atlas_cut.mesh, r.packing.UV, /*v_up=*/false);
  if (r.metrics.flipped_triangles > 0)
    r.warnings.push_back(std::to_string(r.metrics.flipped_triangles) + " flipped triangles in the atlas");

  BakeMode bake = options.bake;
  if (bake == BakeMode::vertex_colors && r.layout_mesh.C.rows() == 0) {
    r.warnings.push_back("bake: the model has no vertex colors; baked the checker instead");
    bake = BakeMode::checker;
  }
  if (bake != BakeMode::none) {
    clock.start("bake");
    texture::RasterOptions raster_options;
    raster_options.width = raster_options.height = options.pack.resolution;
    const texture::RasterResult raster = texture::rasterize(r.layout.F, r.layout.uv, raster_options);
    const int rings = std::max(2 * options.pack.padding, 4);
    if (bake == BakeMode::transfer) {
      TransferTexturesOptions transfer_options;
      transfer_options.dilate_rings = rings;
      TransferTexturesResult transfer = transferred_textures(model, r.layout, r.layout_mesh, raster, transfer_options);
      for (const auto& w : transfer.warnings) r.warnings.push_back("bake: " + w);
      r.transferred = std::move(transfer.textures);
      for (const TransferredTexture& t : r.transferred)
        if (t.slot == texture::TextureSlot::kBaseColor) r.base_color = t.image;
      if (r.transferred.empty()) {
        bake = r.layout_mesh.C.rows() > 0 ? BakeMode::vertex_colors : BakeMode::checker;
        r.warnings.push_back("bake: no material of the model has a texture to transfer; baked the " +
                             std::string(bake == BakeMode::checker ? "checker" : "vertex colors") + " instead");
      }
    }
    if (bake != BakeMode::transfer) {
      texture::CheckerOptions checker = options.checker;
      checker.texel_density = r.packing.texel_density;
      texture::Image image = bake == BakeMode::checker ? texture::bake_checker(r.layout_mesh, raster, checker)
                                                       : texture::bake_vertex_colors(r.layout_mesh, raster);
      texture::DilateOptions dilate_options;
      dilate_options.rings = rings;
      r.base_color = texture::dilate(image, raster.face, dilate_options).image;
    }
  }
  clock.stop();
  return r;
}

void write_result(const texture::Model& model, const RunResult& result, const std::filesystem::path& out,
                  const WriteResultOptions& options) {
  texture::WriteOptions write_options;
  write_options.keep_old_uv_as_texcoord1 = options.keep_old_uvs;
  const bool jpeg = options.image_format == texture::ImageFormat::kJpeg;
  auto bake = [&](const texture::Image& image, texture::TextureSlot slot, const std::vector<int>& materials,
                  const std::string& name) {
    texture::WriteImageOptions image_options;
    image_options.format = options.image_format;
    image_options.bits = jpeg ? 8 : options.image_bits;
    image_options.srgb = texture::is_color_slot(slot);
    const auto bytes = texture::encode_image(image, image_options);
    for (int material : materials)
      write_options.baked.push_back(
          {material, jpeg ? "image/jpeg" : "image/png", {bytes.begin(), bytes.end()}, name, slot});
  };
  if (!result.transferred.empty()) {
    for (const TransferredTexture& t : result.transferred)
      bake(t.image, t.slot, t.materials, "texflat_" + texture::to_string(t.slot));
  } else if (!result.base_color.empty()) {
    std::vector<int> every_material;  // -1: primitives without a material
    for (int material = -1; material < static_cast<int>(model.materials.size()); ++material)
      every_material.push_back(material);
    bake(result.base_color, texture::TextureSlot::kBaseColor, every_material, "texflat_base_color");
  }
  texture::write_gltf(model, &result.layout, out, write_options);
}

}  // namespace pipeline
