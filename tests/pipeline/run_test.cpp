// pipeline::run's atlas size (--texels-per-unit instead of --resolution) and its stage
// reports (RunOptions::on_stage and on_progress).
#include "pipeline/run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/shapes.h"
#include "tests/support/data.h"

namespace {

TEST(Run, TexelsPerUnitChoosesTheAtlasSize) {
  const io::Model sphere = io::model_from_mesh(mesh::make_icosphere(3), "sphere");
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::none;
  options.pack.resolution = 256;
  options.texels_per_unit = 300.0;
  const pipeline::RunResult r = pipeline::run(sphere, options);
  EXPECT_NE(r.atlas_resolution, 256);
  EXPECT_EQ(r.atlas_resolution % 4, 0);
  EXPECT_NEAR(r.packing.texel_density, 300.0, 0.05 * 300.0);
  RecordProperty("atlas_resolution", r.atlas_resolution);
  RecordProperty("texel_density", std::to_string(r.packing.texel_density));
  // A density below the smallest atlas is clamped (as one above the largest), with a warning.
  options.texels_per_unit = 1.0;
  const pipeline::RunResult small = pipeline::run(sphere, options);
  EXPECT_EQ(small.atlas_resolution, 64);
  EXPECT_TRUE(std::any_of(small.warnings.begin(), small.warnings.end(),
                          [](const std::string& w) { return w.find("made 64^2") != std::string::npos; }));
  // Above max_page_resolution: pages of that size at the density asked, every face on one.
  options.texels_per_unit = 300.0;
  options.max_page_resolution = 256;
  const pipeline::RunResult paged = pipeline::run(sphere, options);
  EXPECT_GT(paged.pages, 1);
  EXPECT_EQ(paged.atlas_resolution, 256);
  EXPECT_EQ(paged.packing.texel_density, 300.0);
  ASSERT_EQ(paged.layout.face_page.size(), paged.layout.F.rows());
  EXPECT_EQ(paged.layout.face_page.maxCoeff(), paged.pages - 1);
  RecordProperty("pages", paged.pages);
  options.max_page_resolution = 32;  // below the smallest atlas
  EXPECT_THROW(pipeline::run(sphere, options), mesh::InvalidInput);
}

// Over a run of two cut + flatten + refine rounds, each stage is announced once and its
// fraction never decreases, ending at 1: a progress bar fed by them only moves forward.
TEST(Run, StageFractionsOnlyMoveForwardOverTheRounds) {
  const io::Model model = io::load_model(test_support::model_file("suzanne.obj"));
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::none;
  options.pack.resolution = 256;
  std::vector<std::string> stages;
  std::map<std::string, std::vector<double>> fractions;
  options.on_stage = [&](const std::string& stage) { stages.push_back(stage); };
  options.on_progress = [&](double fraction) { fractions[stages.back()].push_back(fraction); };
  const pipeline::RunResult r = pipeline::run(model, options);
  ASSERT_GE(r.flatten_rounds, 2);
  EXPECT_EQ(stages, (std::vector<std::string>{"prepare", "seams", "flatten", "pack", "bake"}));
  for (const std::string& stage : stages) {
    const std::vector<double>& f = fractions[stage];
    ASSERT_FALSE(f.empty()) << stage;
    EXPECT_TRUE(std::is_sorted(f.begin(), f.end())) << stage;
    EXPECT_GE(f.front(), 0.0) << stage;
    EXPECT_EQ(f.back(), 1.0) << stage;
  }
  // The rounds share the flatten line: the second starts where the first ended (at 1/3).
  const std::vector<double>& flatten = fractions["flatten"];
  EXPECT_GT(std::count_if(flatten.begin(), flatten.end(), [](double f) { return f > 0.0 && f <= 0.5; }), 0);
  EXPECT_GT(std::count_if(flatten.begin(), flatten.end(), [](double f) { return f > 0.5 && f < 1.0; }), 0);
  // The times still part the stages and their rounds.
  for (const char* stage : {"seams", "flatten", "refine"})
    EXPECT_TRUE(std::any_of(r.times.begin(), r.times.end(), [&](const pipeline::StageTime& t) { return t.stage == stage; }))
        << stage;
}

// The Duck's second round, within the bound, ends longer than its first: with one unimproved
// round allowed (the default) the rounds stop there, and the seams are the first round's, as
// the third round (allowed with no limit) does not shorten them either.
TEST(Run, RoundsStopAfterOneThatIsNoShorter) {
  const io::Model duck = io::load_model(test_support::model_file("Duck/Duck.gltf"));
  pipeline::RunOptions options;
  options.bake = pipeline::BakeMode::none;
  const pipeline::RunResult stopped = pipeline::run(duck, options);
  options.max_unimproved_rounds = 0;
  const pipeline::RunResult all = pipeline::run(duck, options);
  ASSERT_GE(all.rounds.size(), 3u);
  EXPECT_EQ(stopped.rounds.size(), 2u);
  EXPECT_TRUE(stopped.bound_met);
  EXPECT_EQ(stopped.cut.seams.is_seam_edge, all.cut.seams.is_seam_edge);
  EXPECT_EQ(stopped.packing.charts, all.packing.charts);
  RecordProperty("rounds_without_limit", static_cast<int>(all.rounds.size()));
}

}  // namespace
