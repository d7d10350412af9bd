#include "pipeline/run.h"

#include <chrono>

#include "pipeline/uv_layout.h"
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

}  // namespace

std::string to_string(BakeMode mode) {
  switch (mode) {
    case BakeMode::none: return "none";
    case BakeMode::checker: return "checker";
    case BakeMode::vertex_colors: return "vertex-colors";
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
  r.flattening = abf::flatten(r.cut.cut.mesh, options.flatten);
  for (const auto& w : r.flattening.warnings) r.warnings.push_back("flatten: " + w);
  Eigen::MatrixXd uv = r.flattening.UV;

  if (options.refine) {
    clock.start("refine");
    r.refinement = abf::refine_lengths(r.cut.cut.mesh, uv, options.refine_options);
    for (const auto& w : r.refinement->warnings) r.warnings.push_back("refine: " + w);
    uv = r.refinement->UV;
  }

  clock.start("pack");
  r.packing = texture::pack_charts(r.cut.cut.mesh, uv, options.pack);
  r.layout = uv_layout(model, r.prepared, r.cut.cut, r.packing.UV);
  r.layout_mesh = mesh_of_layout(model, r.layout);
  r.metrics = abf::uv_metrics(r.cut.cut.mesh, r.packing.UV, /*v_up=*/false);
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
    texture::CheckerOptions checker = options.checker;
    checker.texel_density = r.packing.texel_density;
    texture::Image image = bake == BakeMode::checker ? texture::bake_checker(r.layout_mesh, raster, checker)
                                                     : texture::bake_vertex_colors(r.layout_mesh, raster);
    texture::DilateOptions dilate_options;
    dilate_options.rings = std::max(2 * options.pack.padding, 4);
    r.base_color = texture::dilate(image, raster.face, dilate_options).image;
  }
  clock.stop();
  return r;
}

}  // namespace pipeline
