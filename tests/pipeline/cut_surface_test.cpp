#include "pipeline/cut_surface.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "seams/mesh/shapes.h"
#include "texture/io/load_model.h"
#include "tests/support/data.h"

namespace pipeline {
namespace {

// Issue 3: after cutting, every component of every model of data/models is a disk (Euler
// characteristic 1, one boundary loop), whatever its format, genus or boundaries.
TEST(CutSurface, EverySharedModelBecomesDisks) {
  int models = 0;
  for (const std::filesystem::path& file : test_support::data_files("models", {".off", ".obj", ".ply", ".glb", ".gltf"})) {
    SCOPED_TRACE(file.string());
    const io::Model model = io::load_model(file);
    const PreparedSurface prepared = prepare_surface(model);
    const CutSurface cut = cut_surface(prepared);
    const auto& m = cut.cut.mesh;
    const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
    EXPECT_TRUE(all_disks(topo, m.F));
    // Cutting keeps the components: one chart per component of the surface.
    EXPECT_EQ(mesh::component_stats(topo, m.F).size(),
              mesh::component_stats(prepared.topology, prepared.surface.F).size());
    ++models;
  }
  EXPECT_GE(models, 17);
}

TEST(CutSurface, DisksAreLeftWholeOnlyWhenAsked) {
  io::Model model;
  model.mesh = mesh::make_hemisphere(8, 24);
  model.source = "hemisphere";
  const PreparedSurface prepared = prepare_surface(model);
  CutOptions keep;
  keep.skip_if_disks = true;
  const CutSurface whole = cut_surface(prepared, keep);
  EXPECT_TRUE(whole.skipped);
  EXPECT_EQ(whole.cut.mesh.num_vertices(), prepared.surface.num_vertices());
  const CutSurface cut = cut_surface(prepared);
  EXPECT_FALSE(cut.skipped);
  EXPECT_TRUE(all_disks(mesh::build_edge_topology(cut.cut.mesh.F, cut.cut.mesh.num_vertices()), cut.cut.mesh.F));
}

}  // namespace
}  // namespace pipeline
