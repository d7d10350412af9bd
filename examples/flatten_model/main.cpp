// texflat's stages called one by one, as a library: seams, cut, ABF++, length refinement,
// atlas, metrics. Without an argument it flattens the built-in spiky sphere; with one it
// loads that model (glTF, OBJ, PLY, OFF) and welds and repairs it first.
//   flatten_model [MODEL]
// Prints one "name value" line per number.
#include <exception>
#include <iostream>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "abf/uv_metrics.h"
#include "pipeline/prepare.h"
#include "pipeline/uv_layout.h"
#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"
#include "texture/atlas/pack_charts.h"
#include "texture/io/load_model.h"

int main(int argc, char** argv) {
  try {
    mesh::TriMesh surface;
    if (argc > 1) {
      const io::Model model = io::load_model(argv[1]);
      surface = pipeline::prepare_surface(model).surface;  // welded, repaired
    } else {
      surface = mesh::make_spiky_sphere(3);
    }
    const mesh::EdgeTopology topology = mesh::build_edge_topology(surface.F, surface.num_vertices());

    const seams::SeamResult seams = seams::compute_seams(surface, topology);  // Sheffer 2002
    const seams::CutMesh cut = seams::cut_mesh(surface, topology, seams.is_seam_edge);
    const abf::Flattening flat = abf::flatten(cut.mesh);                       // ABF++
    const abf::RefineResult refined = abf::refine_lengths(cut.mesh, flat.UV, {}, flat.vertex_rank);  // Ceres
    const atlas::PackResult atlas = atlas::pack_charts(cut.mesh, refined.UV);
    // The packer may split charts (self-overlap, wasteful necks): its UVs are per vertex of
    // the cut mesh with those splits.
    const seams::CutMesh atlas_mesh = pipeline::atlas_cut(cut, atlas);
    const abf::UvMetrics m = abf::uv_metrics(atlas_mesh.mesh, atlas.UV, /*v_up=*/false);

    std::cout << "faces " << surface.num_faces() << "\n"
              << "selected_nodes " << seams.selected_nodes << "\n"
              << "seam_edges " << seams.seam_edges << "\n"
              << "method " << abf::to_string(flat.method_used) << "\n"
              << "flattened_charts " << flat.components << "\n"
              << "atlas_charts " << m.charts << "\n"
              << "neck_pieces " << atlas.neck_pieces << "\n"
              << "flips " << m.flipped_triangles << "\n"
              << "angle_distortion_mean " << m.angle_distortion_mean << "\n"
              << "stretch_l2 " << m.stretch_l2 << "\n"
              << "utilization " << atlas.utilization << "\n";
    for (const auto& w : flat.warnings) std::cout << "warning " << w << "\n";
  } catch (const std::exception& e) {
    std::cerr << "flatten_model: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
