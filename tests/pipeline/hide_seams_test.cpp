// Seams where nobody looks (issue 23) through the whole pipeline: --hide-seams 0 is today's
// run exactly, and the default hides seams somewhat within the same distortion bound.
#include <gtest/gtest.h>

#include "pipeline/run.h"
#include "pipeline/summary.h"
#include "tests/support/data.h"

namespace {

pipeline::RunOptions options_with(double gamma) {
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::none;
  options.hide.gamma = gamma;
  return options;
}

TEST(HideSeams, ZeroGammaIsThePlainRun) {
  const io::Model model = io::load_model(test_support::model_file("suzanne.obj"));
  const pipeline::RunResult plain = pipeline::run(model, options_with(0.0));
  EXPECT_TRUE(plain.seam_factor.empty());
  const pipeline::RunSummary s = pipeline::summarize(model, plain);
  // texflat run suzanne.obj --bake none, whose seams no visibility weighs.
  EXPECT_EQ(s.seam_edges, 98);
  EXPECT_DOUBLE_EQ(s.seam_length, 15.324970910363085);
  EXPECT_DOUBLE_EQ(s.E_d, 4.0880547429163272);
  // Visibility is measured but weighs nothing: another view set gives the same seams.
  pipeline::RunOptions front = options_with(0.0);
  front.hide.visibility.views = visibility::ViewSet::front;
  const pipeline::RunResult other = pipeline::run(model, front);
  EXPECT_EQ(other.cut.seams.is_seam_edge, plain.cut.seams.is_seam_edge);
  EXPECT_EQ(other.packing.face_chart, plain.packing.face_chart);
  EXPECT_NE(other.visibility.V, plain.visibility.V);
  EXPECT_GT(s.visible_seam_length, 0.0);
  EXPECT_LT(s.visible_seam_length, s.seam_length_normalized);
}

TEST(HideSeams, GammaTwoHidesSeamsWithinTheBound) {
  const io::Model model = io::load_model(test_support::model_file("suzanne.obj"));
  const pipeline::RunSummary plain = pipeline::summarize(model, pipeline::run(model, options_with(0.0)));
  const pipeline::RunOptions options;
  EXPECT_EQ(options.hide.gamma, 0.0);  // plain lengths unless asked
  const pipeline::RunResult hidden = pipeline::run(model, options_with(2.0));
  const pipeline::RunSummary s = pipeline::summarize(model, hidden);
  EXPECT_EQ(hidden.seam_factor.size(), static_cast<size_t>(hidden.prepared.topology.num_edges()));
  EXPECT_LE(s.E_d, options.max_distortion);
  EXPECT_LT(s.visible_seam_length, 0.95 * plain.visible_seam_length);  // 0.91 at gamma 2
  EXPECT_LT(s.seam_length_normalized, 1.25 * plain.seam_length_normalized);
  RecordProperty("visible_ratio", std::to_string(s.visible_seam_length / plain.visible_seam_length));
  RecordProperty("length_ratio", std::to_string(s.seam_length_normalized / plain.seam_length_normalized));
}

}  // namespace
