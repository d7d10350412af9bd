#pragma once
// Flattening of a cut mesh, one chart per connected component: ABF++ angles
// (abf/flatten_angles.h) laid out by least squares (abf/angles_to_uv.h), with LSCM
// (abf/lscm.h) as the fallback when Newton does not converge (a warning, never silent); the
// layout of the unconverged angles is kept instead when it has no more flipped triangles.
// A component whose layout still flips triangles gets Tutte's convex embedding
// (abf/convex_embedding.h) instead, which cannot flip (warned too).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "abf/flatten_angles.h"
#include "seams/mesh/mesh.h"

namespace abf {

struct Flattening {
  // #V x 2 per input (cut-mesh) vertex, math convention (v up; ccw faces have positive
  // signed UV area, charts are never mirrored). Unit-free isometric scale: each chart's
  // UV area equals its 3D area. Charts sit side by side (disjoint bounding boxes, shelf
  // rows); rows of vertices no face uses are 0.
  Eigen::MatrixXd UV;
  // 3F radians: the solved ABF angles on ABF components; the angles of the UV layout
  // on LSCM components.
  Eigen::VectorXd corner_angles;
  std::vector<int> iterations;                       // per component: Newton steps (0 for LSCM)
  std::vector<std::vector<double>> residual_history; // per component: ABF relative constraint
                                                     // residual per step (see AnglesResult);
                                                     // kept for fallbacks, empty for LSCM-only
  std::vector<Method> component_method;              // per component: method of its UVs
  Method method_used = Method::abf;                  // abf iff every component used ABF, else
                                                     // convex if any component needed it, else lscm
  std::vector<std::string> warnings;                 // fallbacks, flips, clamped angles
  int flipped_triangles = 0;                         // faces (not 3D-degenerate) with UV area <= 0
  double seconds_solve = 0.0;                        // wall time of the angle solves
  double seconds_layout = 0.0;                       // wall time of layouts (incl. LSCM)
  int components = 0;
  int reused_charts = 0;                             // taken unchanged from the ChartCache
  Eigen::VectorXi face_component;                    // #F component id (mesh::face_components)
  // #V: a fill-reducing order of the cut mesh's vertices (abf::fill_reducing_rank of each
  // chart, charts one after another, unused vertices last), for later sparse solves on the
  // same mesh: pass it to abf::refine_lengths (ordering a 1M-face mesh costs about 1 s).
  std::vector<int> vertex_rank;
};

// One component's flattening, in the vertex order of mesh::submesh of its faces.
struct ChartFlattening {
  Eigen::MatrixXd V;                  // the chart itself: what a cache entry is matched on
  Eigen::MatrixXi F;
  Eigen::MatrixXd UV;                 // lower-left corner of its box at (0, 0)
  Eigen::VectorXd corner_angles;      // 3F, as Flattening::corner_angles
  std::vector<int> rank;              // fill-reducing order of its vertices
  int iterations = 0;
  std::vector<double> residual_history;
  Method method = Method::abf;
  std::vector<std::string> warnings;  // without the "component i (n faces): " prefix
  int flipped_triangles = 0;
};

// The charts of the last abf::flatten call that was given this cache (same AbfOptions
// assumed): a chart whose positions and faces are identical in the next call is taken
// from here instead of being solved again (the pipeline's distortion rounds re-cut a model
// near a few vertices and leave most charts as they were). A mesh that is one component
// using every vertex is solved in place and not cached.
struct ChartCache {
  std::vector<ChartFlattening> charts;
};

// cut_mesh: V #V x 3 finite, F #F x 3 ccw; every connected component a topological disk
// (manifold, consistently oriented, one boundary loop).
// Throws mesh::InvalidInput naming the component/face otherwise (or without faces),
// mesh::SolverFailure when even LSCM cannot be solved or on cancel (options.progress).
// cache: optional, read and then replaced by this call's charts.
Flattening flatten(const mesh::TriMesh& cut_mesh, const AbfOptions& options = {}, ChartCache* cache = nullptr);

}  // namespace abf
