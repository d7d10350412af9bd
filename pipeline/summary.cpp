#include "pipeline/summary.h"

#include <cmath>

#include "seams/mesh/geometry.h"
#include "texture/io/material_textures.h"

namespace pipeline {

RunSummary summarize(const io::Model& model, const RunResult& r) {
  RunSummary s;
  s.file = model.source.string();
  s.faces = r.prepared.surface.num_faces();
  s.selected_nodes = r.cut.seams.selected_nodes;
  s.seam_edges = r.cut.seams.seam_edges + r.packing.added_seam_edges;
  s.seam_length = r.cut.seams.total_length + r.packing.added_seam_length;
  const double area = mesh::face_areas(r.prepared.surface).sum();
  s.seam_length_normalized = area > 0 ? s.seam_length / std::sqrt(area) : 0.0;
  if (r.visibility.V.size() == r.prepared.topology.num_edges() && area > 0)
    s.visible_seam_length =
        visibility::visible_length(r.prepared.surface, r.prepared.topology, r.visibility.V,
                                   atlas_seam_edges(r.prepared, r.cut.seams.is_seam_edge, r.packing)) /
        std::sqrt(area);
  s.neck_cut_length = r.packing.added_seam_length + r.adopted_atlas_cut_length;
  s.atlas_cut_edges = r.packing.added_seam_edges;
  s.paper_seam_edges = r.paper_seam_edges;
  s.max_distortion = r.max_distortion;
  s.E_d = 4.0 * r.metrics.symmetric_dirichlet_mean;
  s.predicted_E_d = r.seam_search.predicted_energy;
  s.layout_E_d = r.layout_distortion;
  s.bound_met = r.bound_met;
  s.charts = r.packing.charts;
  s.neck_pieces = r.packing.neck_pieces;
  s.overlap_pieces = r.packing.overlap_pieces;
  s.uv_float_repairs = r.packing.float_repairs;
  s.added_branches = r.added_branches;
  s.pruned_branches = r.pruned_branches;
  s.shortened_paths = r.shortened_paths;
  s.split_failed_charts = r.split_failed_charts;
  s.predictions = r.predictions;
  s.flatten_rounds = r.flatten_rounds;
  s.flatten_solves = r.flatten_solves;
  s.reused_charts = r.reused_charts;
  s.seam_start = r.seam_start;
  s.rounds = r.rounds;
  s.method = abf::to_string(r.flattening.method_used);
  s.bake = r.bake;
  for (const TransferredTexture& t : r.transferred) s.transferred_slots.push_back(io::slot_name(t.slot));
  s.metrics = r.metrics;
  s.utilization = r.packing.utilization;
  s.pages = r.pages;
  s.atlas_resolution = r.atlas_resolution;
  s.times = r.times;
  s.warnings = r.warnings;
  return s;
}

}  // namespace pipeline
