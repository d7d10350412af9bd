// abf::refine_lengths on bumpy grids of ~100K and ~1M faces, starting from the planar
// projection of make_grid (flip-free). Reports wall seconds per solve plus the Ceres
// iterations, energy before/after and seconds per iteration as counters.
#include <benchmark/benchmark.h>

#include "abf/refine_lengths.h"
#include "pipeline/tune_allocator.h"
#include "seams/shapes.h"

namespace {

void BM_RefineBumpyGrid(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const seams::TriMesh mesh = seams::make_grid(n, n, 0.1, 3);
  const Eigen::MatrixXd UV = mesh.V.leftCols(2);  // z-up grid: ccw in the xy plane
  abf::RefineOptions options;
  options.max_seconds = 600;
  abf::RefineResult result;
  for (auto _ : state) {
    result = abf::refine_lengths(mesh, UV, options);
    benchmark::DoNotOptimize(result.UV.data());
  }
  state.counters["faces"] = mesh.num_faces();
  state.counters["iterations"] = result.iterations;
  state.counters["energy_before"] = result.energy_before;
  state.counters["energy_after"] = result.energy_after;
  state.counters["flipped_after"] = result.flipped_after;
  state.counters["s_per_iteration"] = result.seconds / std::max(1, result.iterations);
  state.SetLabel(result.termination);
}

}  // namespace

// 224^2 * 2 = 100,352 faces; 707^2 * 2 = 999,698 faces.
BENCHMARK(BM_RefineBumpyGrid)->Arg(224)->Arg(707)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

int main(int argc, char** argv) {
  pipeline::tune_allocator();  // as the texflat program does
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
