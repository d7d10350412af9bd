// Per-edge ambient visibility (issue 23): the whole of edge_visibility (Embree scene build,
// one packet of 16 rays per edge's front half) on the bumpy benchmark sphere at 100K and 1M
// faces (`texflat sample --shape bumpy`), for each view set.
#include <benchmark/benchmark.h>

#include <map>

#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"
#include "seams/visibility/visibility.h"

namespace {

struct Input {
  mesh::TriMesh mesh;
  mesh::EdgeTopology topo;
};

const Input& bumpy(int faces) {
  static std::map<int, Input> cache;
  if (!cache.count(faces)) {
    Input in{mesh::make_bumpy_sphere(faces), {}};
    in.topo = mesh::build_edge_topology(in.mesh.F, in.mesh.num_vertices());
    cache.emplace(faces, std::move(in));
  }
  return cache.at(faces);
}

void BM_EdgeVisibility(benchmark::State& state) {
  const Input& in = bumpy(static_cast<int>(state.range(0)));
  visibility::VisibilityOptions options;
  options.views = static_cast<visibility::ViewSet>(state.range(1));
  visibility::EdgeVisibility last;
  for (auto _ : state) {
    last = visibility::edge_visibility(in.mesh, in.topo, options);
    benchmark::DoNotOptimize(last.V.data());
  }
  state.counters["faces"] = in.mesh.num_faces();
  state.counters["edges"] = in.topo.num_edges();
  state.counters["rays"] = static_cast<double>(last.rays);
  state.counters["mean_V"] = last.V.mean();
}
BENCHMARK(BM_EdgeVisibility)
    ->ArgsProduct({{100000, 1000000}, {0, 1, 2}})
    ->ArgNames({"faces", "views"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
