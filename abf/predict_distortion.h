#pragma once
// A cheap predictor of how far a set of seams lets a surface flatten: the conformal map
// whose log scale u vanishes on the cut and the boundary (the minimal-area-distortion
// conformal flattening of Springborn et al. and BFF) solves one Poisson problem,
// L u = -K, with L the cotangent Laplacian and K the angle defects. Cutting along a seam
// only adds Dirichlet vertices, so every seam set of one surface shares one matrix
// pattern, analyzed once. A prediction moves the last factorization to its seams by row
// modifications (a rank-2 update per vertex that changes) when few vertices change, else
// factorizes anew; then one solve: a fraction of one ABF++ Newton step. The pipeline's seam search (pipeline/bounded_seams.h)
// ranks and prunes seams with it and checks the real flattening only at the end.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace abf {

// A log scale beyond this is a failed cut already (area ratio e^40); energies computed from
// u clamp it there, so that such a seam set simply loses every comparison.
constexpr double kMaxLogScale = 20.0;

struct DistortionPrediction {
  Eigen::VectorXd u;            // #V log scale; 0 on cut, boundary and unused vertices
  Eigen::VectorXd face_energy;  // #F predicted E_d (sigma1^2 + sigma1^-2 + sigma2^2 + sigma2^-2) of each
                                // face, with each chart scaled to its 3D area (as abf::flatten does)
  Eigen::VectorXd face_area;    // #F 3D areas (0 for degenerate faces)
  Eigen::VectorXi face_chart;   // #F chart id: faces joined across edges that are neither seam nor boundary
  int charts = 0;
  double energy = 4.0;          // area-weighted mean of face_energy (4 = isometric)
  // #V: at fixed vertices the curvature the cut concentrates there, |K_v + (L u)_v| (the
  // cone a seam vertex absorbs; what its removal would spread over the chart); 0 elsewhere.
  Eigen::VectorXd absorbed;
};

// The fill-reducing order the predictor's factor takes: hundreds of solves and row
// modifications stream that factor, so METIS is tried from far smaller meshes than for a
// system factored once (its fill is a fifth to a quarter below AMD's on large smooth meshes,
// at the cost of one ordering). Computing it once lets every predictor of one surface share it.
constexpr int kPredictionDissectionFrom = 30000;
std::vector<int> prediction_rank(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo);

class DistortionPredictor {
 public:
  // Analyzes the Laplacian's pattern once. mesh manifold and oriented, topo its topology;
  // vertex_rank: prediction_rank(mesh, topo), computed here when empty.
  DistortionPredictor(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const std::vector<int>& vertex_rank = {});
  ~DistortionPredictor();
  DistortionPredictor(const DistortionPredictor&) = delete;
  DistortionPredictor& operator=(const DistortionPredictor&) = delete;

  // The prediction for cutting along is_seam_edge (#E). Throws mesh::SolverFailure when
  // the factorization fails.
  DistortionPrediction predict(const std::vector<bool>& is_seam_edge);

  int predictions() const { return predictions_; }
  // Numeric factorizations among them; the others moved the last one by row modifications.
  int factorizations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int predictions_ = 0;
};

}  // namespace abf
