// pipeline::run's atlas size: --texels-per-unit instead of --resolution.
#include "pipeline/run.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "seams/mesh/shapes.h"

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
}

}  // namespace
