// Seams to a distortion bound (pipeline/bounded_seams.h, RunOptions::max_distortion).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "abf/predict_distortion.h"
#include "abf/refine_lengths.h"
#include "abf/sparse_cholesky.h"
#include "abf/uv_metrics.h"
#include "pipeline/bounded_seams.h"
#include "pipeline/cut_surface.h"
#include "pipeline/run.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/shapes.h"
#include "seams/shortest_paths.h"
#include "seams/mesh/topology.h"
#include "texture/io/load_model.h"
#include "tests/support/data.h"

namespace pipeline {
namespace {


io::Model model_of(const mesh::TriMesh& mesh) {
  io::Model model;
  model.mesh = mesh;
  model.source = "generated";
  return model;
}

RunOptions quick_options() {
  RunOptions o;
  o.bake = BakeMode::none;
  o.pack.resolution = 512;
  o.refine_options.threads = 1;  // a fixed summation order
  return o;
}

int count(const std::vector<bool>& v) { return static_cast<int>(std::count(v.begin(), v.end(), true)); }

TEST(DistortionPredictor, DevelopableSurfacesPredictIsometry) {
  for (const mesh::TriMesh& shape : {mesh::make_open_cylinder(8, 24), mesh::make_open_cone(8, 24)}) {
    const PreparedSurface prepared = prepare_surface(model_of(shape));
    CutOptions cut;
    const CutSurface seams_cut = cut_surface(prepared, cut);
    abf::DistortionPredictor predictor(prepared.surface, prepared.topology);
    const abf::DistortionPrediction p = predictor.predict(seams_cut.seams.is_seam_edge);
    EXPECT_NEAR(p.energy, 4.0, 1e-6);
    EXPECT_EQ(p.charts, 1);
  }
}

TEST(DistortionPredictor, SphereCutShortIsFarFromIsometric) {
  // An icosphere opened by a short path flattens like a stereographic projection.
  const PreparedSurface prepared = prepare_surface(model_of(mesh::make_icosphere(3)));
  const CutSurface cut = cut_surface(prepared);  // the farthest-apart pair: half a great circle
  abf::DistortionPredictor predictor(prepared.surface, prepared.topology);
  const abf::DistortionPrediction p = predictor.predict(cut.seams.is_seam_edge);
  EXPECT_GT(p.energy, 5.0);
  EXPECT_TRUE(std::isfinite(p.energy));
  // More seam, less predicted distortion: add every edge of one hemisphere's meridians.
  std::vector<bool> more = cut.seams.is_seam_edge;
  BoundedSeamsOptions options;
  options.target_energy = 4.3;
  options.prune = false;
  const BoundedSeamsResult grown = bounded_seams(prepared, more, predictor, options);
  EXPECT_EQ(grown.status, BoundedSeamsStatus::reached);
  EXPECT_LE(grown.predicted_energy, 4.3 * (1 + 1e-9));
  EXPECT_GT(grown.added_branches, 0);
  EXPECT_GT(count(grown.is_seam_edge), count(cut.seams.is_seam_edge));
}

// The cow's search from the paper's tree: re-routing the inner paths (key-path exchange)
// leaves shorter seams, still within the target and still cutting into disks.
TEST(BoundedSeams, ShorteningKeepsTheTargetAndTheDisks) {
  const PreparedSurface prepared = prepare_surface(io::load_model(test_support::model_file("cow.obj")));
  const CutSurface cut = cut_surface(prepared);
  BoundedSeamsOptions options;
  options.target_energy = 4.33;
  options.kept_vertices = cut.seams.selection.selected;
  auto length = [&](const std::vector<bool>& seam) {
    double l = 0;
    for (int e = 0; e < prepared.topology.num_edges(); ++e)
      if (seam[e]) l += (prepared.surface.V.row(prepared.topology.EV(e, 0)) - prepared.surface.V.row(prepared.topology.EV(e, 1))).norm();
    return l;
  };
  abf::DistortionPredictor predictor(prepared.surface, prepared.topology);
  const BoundedSeamsResult shortened = bounded_seams(prepared, cut.seams.is_seam_edge, predictor, options);
  options.shorten = false;
  const BoundedSeamsResult plain = bounded_seams(prepared, cut.seams.is_seam_edge, predictor, options);
  EXPECT_EQ(shortened.status, BoundedSeamsStatus::reached);
  EXPECT_EQ(plain.shortened_paths, 0);
  EXPECT_GT(shortened.shortened_paths, 0);
  EXPECT_LT(length(shortened.is_seam_edge), 0.95 * length(plain.is_seam_edge));
  EXPECT_LE(shortened.predicted_energy, options.target_energy * (1 + 1e-9));
  EXPECT_NEAR(predictor.predict(shortened.is_seam_edge).energy, shortened.predicted_energy, 1e-9);
  const seams::CutMesh pieces = seams::cut_mesh(prepared.surface, prepared.topology, shortened.is_seam_edge);
  EXPECT_TRUE(all_disks(mesh::build_edge_topology(pieces.mesh.F, pieces.mesh.num_vertices()), pieces.mesh.F));
}

// Four closed spheres, each cut by a star of three branches, with a target anything meets:
// pruning takes branches in groups (the first, six), but never all three of a star, which were
// its sphere's whole cut (the predictor need not say so: a sphere left whole only has a
// clamped energy).
TEST(BoundedSeams, PruningKeepsEveryComponentCut) {
  // The first sphere is the largest: its branches are the longest per curvature, pruned first.
  const mesh::TriMesh sphere = mesh::make_icosphere(2);
  mesh::TriMesh spheres = sphere;
  spheres.V *= 10.0;
  for (int k = 1; k < 4; ++k) {
    mesh::TriMesh moved = sphere;
    moved.V.col(0).array() += 30.0 * k;
    spheres = mesh::concatenate(spheres, moved);
  }
  const PreparedSurface prepared = prepare_surface(model_of(spheres));
  const auto& topo = prepared.topology;
  const seams::EdgeGraph graph = seams::edge_graph(prepared.surface.num_vertices(), topo.EV,
                                                   Eigen::VectorXd::Ones(topo.num_edges()));
  std::vector<bool> stars(topo.num_edges(), false);
  const int n = sphere.num_vertices();
  for (int k = 0; k < 4; ++k) {
    const seams::ShortestPaths from_center = seams::shortest_paths(graph, {k * n});
    std::vector<int> ends;
    for (int v = k * n + 1; v < (k + 1) * n && ends.size() < 3; ++v)
      if (from_center.distance(v) >= 4 && std::all_of(ends.begin(), ends.end(), [&](int w) {
            return seams::shortest_paths(graph, {w}).distance(v) >= 4;
          }))
        ends.push_back(v);
    ASSERT_EQ(ends.size(), 3u);
    for (int v : ends)
      for (int w = v; from_center.pred_edge(w) >= 0; w = seams::other_endpoint(graph, from_center.pred_edge(w), w))
        stars[from_center.pred_edge(w)] = true;
  }
  abf::DistortionPredictor predictor(prepared.surface, prepared.topology);
  BoundedSeamsOptions options;
  options.target_energy = 1e12;
  options.shorten = false;
  const BoundedSeamsResult pruned = bounded_seams(prepared, stars, predictor, options);
  EXPECT_GE(pruned.pruned_branches, 4);
  const seams::CutMesh pieces = seams::cut_mesh(prepared.surface, topo, pruned.is_seam_edge);
  EXPECT_TRUE(all_disks(mesh::build_edge_topology(pieces.mesh.F, pieces.mesh.num_vertices()), pieces.mesh.F));
}

TEST(DistortionPredictor, RowUpdatesPredictLikeAFreshFactorization) {
  // One predictor walks through seam sets that differ by a few edges (row modifications)
  // and by many (new factorizations); each prediction must equal a fresh predictor's.
  const PreparedSurface prepared = prepare_surface(model_of(mesh::make_icosphere(3)));
  const CutSurface cut = cut_surface(prepared);
  abf::DistortionPredictor walker(prepared.surface, prepared.topology);
  std::vector<bool> seam = cut.seams.is_seam_edge;
  const int ne = prepared.topology.num_edges();
  std::vector<std::vector<bool>> sets = {seam};
  for (int step = 0; step < 6; ++step) {
    // Grow by one edge touching the cut, or by many (every 7th edge), or shrink back.
    if (step == 3) {
      for (int e = 0; e < ne; e += 7) seam[e] = true;
    } else if (step == 5) {
      seam = sets[1];
    } else {
      for (int e = 0; e < ne; ++e) {
        const int a = prepared.topology.EV(e, 0), b = prepared.topology.EV(e, 1);
        bool touches = false;
        for (int f = 0; f < ne && !touches; ++f)
          touches = seam[f] && (prepared.topology.EV(f, 0) == a || prepared.topology.EV(f, 1) == a ||
                                prepared.topology.EV(f, 0) == b || prepared.topology.EV(f, 1) == b);
        if (!seam[e] && touches) {
          seam[e] = true;
          break;
        }
      }
    }
    sets.push_back(seam);
  }
  for (const std::vector<bool>& s : sets) {
    const abf::DistortionPrediction walked = walker.predict(s);
    abf::DistortionPredictor fresh(prepared.surface, prepared.topology);
    const abf::DistortionPrediction p = fresh.predict(s);
    EXPECT_LT((walked.u - p.u).cwiseAbs().maxCoeff(), 1e-9 * (1 + p.u.cwiseAbs().maxCoeff()));
    EXPECT_NEAR(walked.energy, p.energy, 1e-9 * p.energy);
    EXPECT_EQ(walked.charts, p.charts);
  }
  EXPECT_EQ(walker.predictions(), static_cast<int>(sets.size()));
  EXPECT_LT(walker.factorizations(), walker.predictions());  // the small steps were modifications
  EXPECT_GE(walker.factorizations(), 2);                     // the large one was not
}

TEST(DistortionPredictor, SharedDissectionOrderPredictsLikeAmd) {
  // Above kPredictionDissectionFrom vertices the predictor's order may be METIS's; one order
  // computed for the surface and handed to each predictor predicts what AMD's does.
  const PreparedSurface prepared = prepare_surface(model_of(mesh::make_icosphere(6)));
  ASSERT_GE(prepared.surface.num_vertices(), abf::kPredictionDissectionFrom);
  const CutSurface cut = cut_surface(prepared);
  const std::vector<int> rank = abf::prediction_rank(prepared.surface, prepared.topology);
  const std::vector<int> amd = abf::fill_reducing_rank(prepared.surface.num_vertices(), prepared.topology.EV);
  EXPECT_NE(rank, amd);  // METIS's, with less fill
  abf::DistortionPredictor shared(prepared.surface, prepared.topology, rank);
  abf::DistortionPredictor by_amd(prepared.surface, prepared.topology, amd);
  const abf::DistortionPrediction p = shared.predict(cut.seams.is_seam_edge);
  const abf::DistortionPrediction q = by_amd.predict(cut.seams.is_seam_edge);
  EXPECT_GT(p.energy, 5.0);
  EXPECT_LT((p.u - q.u).cwiseAbs().maxCoeff(), 1e-9 * (1 + q.u.cwiseAbs().maxCoeff()));
  EXPECT_NEAR(p.energy, q.energy, 1e-9 * q.energy);
  EXPECT_EQ(rank, abf::prediction_rank(prepared.surface, prepared.topology));  // reproducible
}

TEST(BoundedSeams, DevelopableSurfacesNeedNoSeamBeyondTopology) {
  RunOptions o = quick_options();
  o.pack.max_splits = 0;  // the unrolled tube is long: the atlas would cut it for utilization
  // The cylinder's two boundary loops are joined by one path, and nothing more.
  const RunResult tube = run(model_of(mesh::make_open_cylinder(8, 24)), o);
  EXPECT_EQ(tube.added_branches, 0);
  EXPECT_EQ(tube.cut.seams.seam_edges, tube.paper_seam_edges);
  EXPECT_EQ(tube.cut.seams.seam_edges, 8);  // one edge per ring
  EXPECT_TRUE(tube.bound_met);
  EXPECT_NEAR(tube.layout_distortion, 4.0, 1e-6);
  EXPECT_EQ(tube.packing.charts, 1);
  // The cone is a disk; flat it needs its apex opened, one path down to the base.
  const RunResult cone = run(model_of(mesh::make_open_cone(8, 24)), o);
  EXPECT_LE(cone.cut.seams.seam_edges, 8);
  EXPECT_TRUE(cone.bound_met);
  EXPECT_LE(cone.layout_distortion, 4.0 + 1e-3);
  EXPECT_EQ(cone.packing.charts, 1);
}

TEST(BoundedSeams, UnreachableBoundIsReported) {
  RunOptions o = quick_options();
  o.max_distortion = 4.0 + 1e-9;  // no curved surface reaches it
  o.seam_search.max_added_branches = 4;
  const RunResult r = run(model_of(mesh::make_spiky_sphere(2)), o);
  EXPECT_FALSE(r.bound_met);
  EXPECT_GT(r.layout_distortion, o.max_distortion);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("bound not met") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(BoundedSeams, BoundHoldsAfterPruningAndSolvesStayFew) {
  for (const char* name : {"cat.off", "rabbit.off", "suzanne.obj", "spot/spot.obj", "cow.obj", "Duck/Duck.gltf"}) {
    SCOPED_TRACE(name);
    const io::Model model = io::load_model(test_support::model_file(name));
    const RunResult r = run(model, quick_options());
    EXPECT_TRUE(r.bound_met);
    EXPECT_LE(r.layout_distortion, 4.1);
    EXPECT_LE(4.0 * r.metrics.symmetric_dirichlet_mean, 4.1);  // packing splits move no UV
    EXPECT_EQ(r.metrics.flipped_triangles, 0);
    EXPECT_LE(r.flatten_solves, 2 * r.packing.charts);
    EXPECT_LE(r.flatten_rounds, quick_options().max_atlas_rounds);
    // The seams kept are those of a round within the bound (a later, shorter one may fail it).
    const auto kept = std::find_if(r.rounds.begin(), r.rounds.end(),
                                   [&](const SeamRound& s) { return s.seam_edges == r.cut.seams.seam_edges; });
    ASSERT_NE(kept, r.rounds.end());
    EXPECT_LE(kept->layout, 4.1);
  }
}

// The cow's first round is within the bound, and its atlas cuts the charts (at necks, where a
// layout overlaps itself). The round after it starts from those cuts and prunes the branches
// they relieve: its seams with the atlas's cuts are shorter than the first round's.
TEST(BoundedSeams, ARoundFromTheAtlasCutsPrunesWhatTheyRelieve) {
  const io::Model model = io::load_model(test_support::model_file("cow.obj"));
  RunOptions o = quick_options();
  o.pack.resolution = 2048;  // the default atlas: its neck cuts
  auto total = [](const RunResult& r) { return r.cut.seams.total_length + r.packing.added_seam_length; };
  const RunResult atlas_rounds = run(model, o);
  o.atlas_round_max_faces = 0;
  const RunResult seams_only = run(model, o);
  EXPECT_TRUE(atlas_rounds.bound_met);
  EXPECT_TRUE(seams_only.bound_met);
  EXPECT_EQ(seams_only.rounds.size(), 1u);  // within the bound and close to it: one round
  ASSERT_GE(atlas_rounds.rounds.size(), 2u);
  EXPECT_LE(atlas_rounds.layout_distortion, o.max_distortion);
  EXPECT_LT(total(atlas_rounds), 0.97 * total(seams_only));
  EXPECT_GE(atlas_rounds.packing.utilization, o.pack.target_utilization);
  // The cuts the later rounds started from still count as the atlas's.
  EXPECT_GT(atlas_rounds.adopted_atlas_cut_length, 0.0);
  EXPECT_LT(atlas_rounds.adopted_atlas_cut_length, atlas_rounds.cut.seams.total_length);
  EXPECT_EQ(seams_only.adopted_atlas_cut_length, 0.0);
  RecordProperty("length_ratio", std::to_string(total(atlas_rounds) / total(seams_only)));
}

// The first `missed` rounds of r above the bound, a later one within it, and the layout kept.
void expect_met_after(const RunResult& r, const RunOptions& o, size_t missed) {
  ASSERT_GT(r.rounds.size(), missed);
  for (size_t i = 0; i < missed; ++i) EXPECT_GT(r.rounds[i].layout, o.max_distortion) << "round " << i;
  EXPECT_TRUE(r.bound_met);
  EXPECT_LE(r.layout_distortion, o.max_distortion);
}

// The quick options with seams kept out of sight (gamma).
RunOptions hidden_options(double gamma) {
  RunOptions o = quick_options();
  o.hide.gamma = gamma;
  return o;
}

// Suzanne with seams kept out of sight: the second round, calibrated on the first, lands just
// above the bound, and a third (allowed while no round met it) brings the layout within (a
// fourth may then prune from the atlas's cuts).
TEST(BoundedSeams, ARoundMoreWhileNoneMetTheBound) {
  const io::Model model = io::load_model(test_support::model_file("suzanne.obj"));
  RunOptions o = hidden_options(5.0);
  const RunResult r = run(model, o);
  expect_met_after(r, o, 2);
  EXPECT_LE(r.rounds[2].layout, o.max_distortion);
  // Two searches start the first round; each later one has its own, smaller budget.
  EXPECT_LE(r.predictions, 2 * o.seam_search.max_predictions +
                               static_cast<int>(r.rounds.size() - 1) * o.later_round_predictions);
  o.max_rounds_unmet = 2;
  const RunResult two = run(model, o);
  EXPECT_EQ(two.rounds.size(), 2u);
  EXPECT_FALSE(two.bound_met);
}

// The truck with hidden seams: its calibrated second round lands just above the bound, as
// the median chart's calibration promised; the third aims by what all the charts pay.
TEST(BoundedSeams, ARoundThatMissedAfterCalibrationAimsByEveryChart) {
  const io::Model truck = io::load_model(test_support::model_file("CesiumMilkTruck/CesiumMilkTruck.gltf"));
  const RunOptions o = hidden_options(2.0);
  const RunResult r = run(truck, o);
  expect_met_after(r, o, 2);
  EXPECT_LT(r.rounds[2].target, r.rounds[1].target);
}

// A model that gets one round only aims lower than a calibrated round, and so cuts more.
TEST(BoundedSeams, ASingleRoundAimsFurtherBelowTheBound) {
  const io::Model cow = io::load_model(test_support::model_file("cow.obj"));
  RunOptions o = quick_options();
  o.second_round_max_faces = 1000;
  const RunResult one = run(cow, o);
  o.single_round_aim = 0.92;
  const RunResult calibrated_aim = run(cow, o);
  ASSERT_EQ(one.rounds.size(), 1u);
  ASSERT_EQ(calibrated_aim.rounds.size(), 1u);
  EXPECT_LT(one.rounds[0].target, calibrated_aim.rounds[0].target);
  EXPECT_LE(one.rounds[0].predicted, one.rounds[0].target * (1 + 1e-12));
  EXPECT_LT(one.layout_distortion, calibrated_aim.layout_distortion);
  EXPECT_GT(one.cut.seams.total_length, calibrated_aim.cut.seams.total_length);
  EXPECT_TRUE(one.bound_met);
}

// Where a round within the bound is the last, its refinement stops once within the aim
// (4 + 0.92 (B - 4)): short of the converged layout, in fewer steps.
TEST(BoundedSeams, AFinalRoundsRefinementStopsAtTheAim) {
  const io::Model cow = io::load_model(test_support::model_file("cow.obj"));
  RunOptions o = quick_options();
  o.second_round_max_faces = 1000;
  const RunResult r = run(cow, o);
  ASSERT_TRUE(r.refinement.has_value());
  ASSERT_EQ(r.rounds.size(), 1u);
  const double aim = 4.0 + 0.92 * (o.max_distortion - 4.0);
  EXPECT_LE(r.layout_distortion, aim);
  const abf::RefineResult converged =
      abf::refine_lengths(r.cut.cut.mesh, r.flattening.UV, o.refine_options, r.flattening.vertex_rank);
  EXPECT_LT(4.0 * abf::uv_metrics(r.cut.cut.mesh, converged.UV).symmetric_dirichlet_mean, r.layout_distortion);
  EXPECT_LT(r.refinement->iterations, converged.iterations);
}

TEST(BoundedSeams, ScaledCowGivesTheSameSeamsAndCharts) {
  const io::Model cow = io::load_model(test_support::model_file("cow.obj"));
  const RunResult base = run(cow, quick_options());
  for (double scale : {1e-4, 1e4}) {
    SCOPED_TRACE(scale);
    io::Model scaled = cow;
    scaled.mesh.V *= scale;
    const RunResult r = run(scaled, quick_options());
    EXPECT_EQ(r.cut.seams.is_seam_edge, base.cut.seams.is_seam_edge);
    EXPECT_EQ(r.packing.charts, base.packing.charts);
    EXPECT_EQ(r.packing.added_seam_edges, base.packing.added_seam_edges);
    EXPECT_EQ(r.flatten_rounds, base.flatten_rounds);
  }
}

}  // namespace
}  // namespace pipeline
