#include "pipeline/failed_charts.h"

#include <algorithm>
#include <cmath>

#include "abf/uv_metrics.h"
#include "pipeline/cut_surface.h"
#include "seams/mesh/geometry.h"
#include "texture/atlas/split_at_neck.h"

namespace pipeline {
namespace {

struct ChartEnergy {
  std::vector<int> faces;
  double area = 0.0;
  double energy = 0.0;  // area-weighted sum of s1^2 + s1^-2 + s2^2 + s2^-2
  bool flipped = false;
};

// Each chart's faces and E_d at the layout's common scale (as the run's E_d is measured).
std::vector<ChartEnergy> chart_energies(const mesh::TriMesh& mesh, const Eigen::MatrixXd& uv,
                                        const Eigen::VectorXi& face_component) {
  const int charts = face_component.size() > 0 ? face_component.maxCoeff() + 1 : 0;
  std::vector<ChartEnergy> out(charts);
  const double k = abf::uv_metrics(mesh, uv).uv_scale;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    ChartEnergy& c = out[face_component(f)];
    c.faces.push_back(f);
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)), p2 = mesh.V.row(mesh.F(f, 2));
    if (mesh::is_degenerate_triangle(p0, p1, p2)) continue;
    const auto d = abf::triangle_distortion(p0, p1, p2, uv.row(mesh.F(f, 0)), uv.row(mesh.F(f, 1)),
                                            uv.row(mesh.F(f, 2)), k);
    if (d.det_sign < 0 || !(d.s2 > 0) || !std::isfinite(d.s1)) {
      c.flipped = true;
      continue;
    }
    const double a = mesh::triangle_area(p0, p1, p2);
    c.area += a;
    c.energy += a * (d.s1 * d.s1 + 1 / (d.s1 * d.s1) + d.s2 * d.s2 + 1 / (d.s2 * d.s2));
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

FailedChartSplit split_failed_charts(const PreparedSurface& prepared, const seams::CutMesh& cut,
                                     const Eigen::MatrixXd& uv, const Eigen::VectorXi& face_component,
                                     double max_distortion, std::vector<bool>& is_seam_edge,
                                     const FailedChartOptions& options) {
  FailedChartSplit out;
  const double threshold = 4.0 + options.excess_factor * std::max(0.0, max_distortion - 4.0);
  std::vector<int> piece_of(prepared.surface.num_faces(), -1);
  for (const ChartEnergy& c : chart_energies(cut.mesh, uv, face_component)) {
    if (static_cast<int>(c.faces.size()) < options.min_faces) continue;
    if (!c.flipped && !(c.area > 0 && c.energy > threshold * c.area)) continue;
    ++out.failed_charts;
    const atlas::NeckSplitResult split = atlas::split_at_neck(cut.mesh, uv, c.faces);
    if (split.pieces.size() < 2) continue;
    std::vector<bool> trial = is_seam_edge;
    const double length = add_cut(prepared, split, piece_of, trial);
    if (!(length > 0) || !cuts_into_disks(prepared, trial)) continue;
    is_seam_edge = std::move(trial);
    ++out.split_charts;
    out.cut_length += length;
  }
  return out;
}

}  // namespace pipeline
