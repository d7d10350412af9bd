// The atlas packer (atlas::pack_charts) on generated charts: 10, 100 and 1000 random charts
// (rectangles, L shapes, frames, staircase strips: tests/texture/atlas/chart_fixtures.h) and one
// tree-shaped chart of about 100K faces, at 2048 texels / padding 4 (the defaults). Counters:
// charts in and out, utilization, scale iterations.
#include <benchmark/benchmark.h>

#include <cmath>

#include "seams/mesh/mesh.h"
#include "tests/texture/atlas/chart_fixtures.h"
#include "texture/atlas/pack_charts.h"

namespace {

void report(benchmark::State& state, const atlas::PackResult& pack, int charts_in) {
  state.counters["charts_in"] = charts_in;
  state.counters["charts_out"] = pack.charts;
  state.counters["utilization"] = pack.utilization;
  state.counters["scale_iterations"] = pack.scale_iterations;
}

void BM_RandomCharts(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  texture_test::random_charts(count, 7, mesh, UV);
  atlas::PackOptions options;
  options.max_splits = static_cast<int>(state.range(1));
  atlas::PackResult pack;
  for (auto _ : state) benchmark::DoNotOptimize(pack = atlas::pack_charts(mesh, UV, options));
  report(state, pack, count);
  state.counters["faces"] = mesh.num_faces();
}
BENCHMARK(BM_RandomCharts)
    ->Args({10, 0})
    ->Args({100, 0})
    ->Args({1000, 0})
    ->Args({10, 12})
    ->Unit(benchmark::kMillisecond);

// One chart shaped like a comb (a spine with teeth: a tree of narrow branches, as spanning-tree
// seams leave), 2 x 224 x 224 cells minus the gaps between teeth: about 100K faces.
void BM_BigTreeChart(benchmark::State& state) {
  mesh::TriMesh mesh;
  mesh.V.resize(0, 3);
  mesh.F.resize(0, 3);
  Eigen::MatrixXd UV(0, 2);
  std::mt19937 rng(3);
  const int n = 224;
  texture_test::append_grid_chart(mesh, UV, n, n, 0.01, 0.3, 1.0, rng,
                                  [&](int i, int j) { return j > n / 6 && (i / 8) % 3 == 2; });
  atlas::PackOptions options;
  options.max_splits = static_cast<int>(state.range(0));
  atlas::PackResult pack;
  for (auto _ : state) benchmark::DoNotOptimize(pack = atlas::pack_charts(mesh, UV, options));
  report(state, pack, 1);
  state.counters["faces"] = mesh.num_faces();
}
BENCHMARK(BM_BigTreeChart)->Arg(0)->Arg(12)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
