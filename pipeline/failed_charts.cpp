#include "pipeline/failed_charts.h"

#include <algorithm>

#include "abf/uv_metrics.h"
#include "pipeline/cut_surface.h"
#include "texture/atlas/split_at_neck.h"

namespace pipeline {
namespace {

struct ChartEnergy {
  std::vector<int> faces;
  double area = 0.0;
  double energy = 0.0;  // area-weighted sum of s1^2 + s1^-2 + s2^2 + s2^-2
  bool flipped = false;
};

// Each chart's faces and E_d at the layout's common scale, from the per-face values the run's
// E_d is measured with (abf::face_distortions; its charts are the cut mesh's components).
std::vector<ChartEnergy> chart_energies(const mesh::TriMesh& mesh, const Eigen::MatrixXd& uv) {
  const abf::FaceDistortions d = abf::face_distortions(mesh, uv);
  std::vector<ChartEnergy> out(d.charts);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const abf::FaceDistortion& t = d.faces[f];
    ChartEnergy& c = out[t.chart];
    c.faces.push_back(f);
    c.flipped = c.flipped || t.flipped;
    if (!t.evaluated || t.flipped) continue;
    c.area += t.area;
    c.energy += t.area * (t.s1 * t.s1 + 1 / (t.s1 * t.s1) + t.s2 * t.s2 + 1 / (t.s2 * t.s2));
  }
  return out;
}

// The surface edges between different pieces of one split (faces are the surface's), added
// to seam; returns their 3D length.
double add_cut(const PreparedSurface& prepared, const atlas::NeckSplitResult& split, std::vector<int>& piece_of,
               std::vector<bool>& seam) {
  const auto& topo = prepared.topology;
  const auto& V = prepared.surface.V;
  for (size_t i = 0; i < split.pieces.size(); ++i)
    for (int f : split.pieces[i]) piece_of[f] = static_cast<int>(i);
  double length = 0.0;
  for (size_t i = 0; i < split.pieces.size(); ++i)
    for (int f : split.pieces[i])
      for (int k = 0; k < 3; ++k) {
        const int e = topo.FE(f, k);
        if (topo.is_boundary_edge(e) || seam[e]) continue;
        const int other = topo.EF(e, 0) == f ? topo.EF(e, 1) : topo.EF(e, 0);
        if (piece_of[other] < 0 || piece_of[other] == static_cast<int>(i)) continue;
        seam[e] = true;
        length += (V.row(topo.EV(e, 0)) - V.row(topo.EV(e, 1))).norm();
      }
  for (const auto& piece : split.pieces)
    for (int f : piece) piece_of[f] = -1;
  return length;
}

// Whether every chart of the surface cut along seam is a disk (what abf::flatten needs).
bool cuts_into_disks(const PreparedSurface& prepared, const std::vector<bool>& seam) {
  const seams::CutMesh cut = seams::cut_mesh(prepared.surface, prepared.topology, seam);
  return all_disks(mesh::build_edge_topology(cut.mesh.F, cut.mesh.num_vertices()), cut.mesh.F);
}

}  // namespace

double failed_chart_energy(double max_distortion, const FailedChartOptions& options) {
  return 4.0 + options.excess_factor * std::max(0.0, max_distortion - 4.0);
}

FailedChartSplit split_failed_charts(const PreparedSurface& prepared, const seams::CutMesh& cut,
                                     const Eigen::MatrixXd& uv, double max_distortion,
                                     std::vector<bool>& is_seam_edge, const FailedChartOptions& options) {
  FailedChartSplit out;
  const double threshold = failed_chart_energy(max_distortion, options);
  struct Split {
    std::vector<bool> seam;  // is_seam_edge with this chart's cut alone
    double length = 0.0;
  };
  std::vector<Split> splits;
  std::vector<bool> all = is_seam_edge;  // every chart's cut
  std::vector<int> piece_of(prepared.surface.num_faces(), -1);
  for (const ChartEnergy& c : chart_energies(cut.mesh, uv)) {
    if (static_cast<int>(c.faces.size()) < options.min_faces) continue;
    if (!c.flipped && !(c.area > 0 && c.energy > threshold * c.area)) continue;
    ++out.failed_charts;
    const atlas::NeckSplitResult split = atlas::split_at_neck(cut.mesh, uv, c.faces);
    if (split.pieces.size() < 2) continue;
    Split s{is_seam_edge, 0.0};
    s.length = add_cut(prepared, split, piece_of, s.seam);
    if (!(s.length > 0)) continue;
    add_cut(prepared, split, piece_of, all);
    splits.push_back(std::move(s));
  }
  if (splits.empty()) return out;
  // One check for all the cuts; only when it fails, each cut is checked on its own.
  if (cuts_into_disks(prepared, all)) {
    is_seam_edge = std::move(all);
    out.split_charts = static_cast<int>(splits.size());
    for (const Split& s : splits) out.cut_length += s.length;
    return out;
  }
  for (const Split& s : splits) {
    std::vector<bool> trial = is_seam_edge;
    for (size_t e = 0; e < trial.size(); ++e) trial[e] = trial[e] || s.seam[e];
    if (!cuts_into_disks(prepared, trial)) continue;
    is_seam_edge = std::move(trial);
    ++out.split_charts;
    out.cut_length += s.length;
  }
  return out;
}

}  // namespace pipeline
