#pragma once
// Atlas packing: all charts at one texel density, rotated (never mirrored) and placed into
// [0,1]^2 for a given resolution with a padding between charts.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "seams/mesh/mesh.h"

namespace atlas {

struct PackOptions {
  int resolution = 2048;        // texels per side of the square atlas
  int padding = 4;              // texels: minimum gap between the texels any two charts touch
                                // (and half of it to the atlas border)
  bool allow_rotation = true;   // rotate charts (minimum-area box, then `orientations` steps)
  int orientations = 16;        // rotations tried per chart over 360 degrees (a multiple of 4;
                                // 4 = quarter turns only), when allow_rotation
  bool split_overlapping = true;  // split a chart whose UV layout overlaps itself into pieces
                                  // that do not (texture/atlas/split_overlapping.h)
  double target_utilization = 0.6;  // while utilization is below this, cut the chart that wastes
                                    // the most of its square box at its narrowest neck
                                    // (texture/atlas/split_at_neck.h) and pack again; the best packing
                                    // tried is kept
  // Neck cuts are seams too: a packing with more of them counts as better only when its
  // utilization gain is at least this per unit of cut length over sqrt(total chart area).
  double min_gain_per_seam = 0.02;
  int max_splits = 12;          // neck cuts tried at most; 0 keeps one chart per component
  double min_split_waste = 0.05;  // a chart is cut only if its square box leaves at least this
                                  // fraction of the total chart area empty
  int split_patience = 3;       // stop after this many cuts in a row that did not raise utilization
  // Each neck-cut round compares cuts of this many of the most wasteful charts, each cut with
  // the smallest piece (a fraction of the chart's area, NeckSplitOptions::min_piece_area)
  // at each of these: small fractions cut off a protruding limb with a short cut, large
  // ones halve a long chart. The shortest cut that reaches the target wins, else the most
  // utilization per length; when none gains, the first (most wasteful chart, first fraction).
  int neck_charts = 2;
  std::vector<double> neck_piece_fractions = {0.2, 0.05, 0.02};
  // Optional #F x 3 cost factors of cut_mesh's edges that neck cuts pay per unit of length
  // (NeckSplitOptions::edge_weight); empty = length alone.
  Eigen::MatrixXd neck_edge_weight;
  // > 0: texels per 3D unit of length, fixed: the charts go onto as many pages of
  // resolution^2 as they need (PackResult::face_page; first fit, largest first). Neck cuts
  // are made only in charts longer than a page, each cut in two until it fits; the density
  // is lowered only for a face longer than a page (no cut splits it) or a chart that still
  // does not fit an empty page (PackResult::texel_density says). 0: one page, at the
  // largest density that fits.
  double texel_density = 0.0;
  double scale_tolerance = 0.005; // relative: the scale search stops when the largest packing
                                  // scale is bracketed this tightly
  std::function<bool(double)> progress; // optional: fraction done in [0,1]; return false to cancel
};

struct PackResult {
  Eigen::MatrixXd UV;         // #V' x 2 in [0,1]^2, glTF convention (origin top-left, v down);
                              // charts are rotated, never mirrored: a ccw face keeps a negative
                              // raw signed UV area. Rows 0..#V-1 are cut_mesh's vertices; the
                              // rows after them are copies of vertices that splitting put on
                              // two or more charts (#V' = #V when nothing was split)
  Eigen::MatrixXi F;          // #F x 3: cut_mesh.F renumbered into UV's rows
  Eigen::VectorXi to_input_vertex;  // #V' -> vertex of cut_mesh (identity on the first #V)
  int overlap_pieces = 0;     // charts added by splitting self-overlapping charts (or charts
                              // whose faces hang together by a vertex only)
  int neck_pieces = 0;        // charts added by neck cuts (target_utilization)
  int added_seam_edges = 0;        // interior edges of cut_mesh whose two faces ended in
                                   // different charts (seams the splits added)
  double added_seam_length = 0.0;  // their 3D length (model units)
  double utilization = 0.0;   // chart UV area / atlas area (of all pages)
  int charts = 0;             // after splitting
  double texel_density = 0.0; // texels per 3D unit of length
  Eigen::VectorXi face_chart; // #F chart id, 0..charts-1 in order of first face
  int pages = 1;              // atlas pages (PackOptions::texel_density; else 1)
  Eigen::VectorXi face_page;  // #F: the page of each face's chart (UV is per page in [0,1]^2)
  int scale_iterations = 0;   // packings tried by the scale search
  int float_repairs = 0;      // faces that rounding UV to glTF's floats inverted, repaired
                              // by moving a vertex a few float steps (snap_uv_to_float)
  bool cancelled = false;     // progress returned false: UV is empty
};

// Packs the charts of cut_mesh (each connected component of F, faces joined through shared
// vertices, is one chart) whose flattening UV (#V x 2, math convention: v up, ccw faces with
// positive signed area) is at isometric scale up to a per-chart factor. A chart whose layout
// overlaps itself is first split into pieces that do not (split_overlapping). Each chart is
// scaled so its UV area equals its 3D area (one texel density for all), rotated to its
// minimum-area bounding box, and then placed (texture/atlas/place_charts.h), largest box first, by
// a first-fit search over a texel bitmap of the atlas over `orientations` rotations, using
// each chart's conservative texel footprint dilated by the padding, so charts fill the holes
// and concavities others leave; a search over the global scale finds the largest scale at
// which everything fits. While utilization < target_utilization, at most max_splits times,
// one of the charts with the largest empty area in their square boxes is cut at a neck (the
// round's candidates: neck_charts, neck_piece_fractions) and everything is packed again; the
// best packing is returned, its extra charts and seam length reported. Split pieces keep
// their UVs (no re-flattening); vertices they share are duplicated (F, to_input_vertex).
// The output is deterministic (integer placement, no threads). Mirrored (cw) faces in UV stay mirrored; the packer adds no reflection.
// Throws mesh::InvalidInput for resolution < 8, padding < 0, orientations not a positive
// multiple of 4, target_utilization outside [0, 1], max_splits < 0, neck_charts < 1, an empty
// neck_piece_fractions or one outside (0, 0.5], UV not #V x 2, non-finite UVs, a negative or non-finite texel_density, or when not even one texel per chart fits.
PackResult pack_charts(const mesh::TriMesh& cut_mesh, const Eigen::MatrixXd& UV,
                       const PackOptions& options = {});

}  // namespace atlas
