// abf::refine_lengths after abf::flatten (as the pipeline runs them) on bumpy grids of ~100K
// and ~1M faces, in one run: wall and process CPU seconds of each stage, their ratio
// (issue 5: the refinement should not cost more than the ABF solve it follows), the Ceres
// iterations, energy before/after and flips after.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "pipeline/tune_process.h"
#include "seams/mesh/shapes.h"

namespace {

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

void BM_FlattenThenRefine(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const mesh::TriMesh mesh = mesh::make_grid(n, n, 0.1, 3);
  abf::RefineOptions options;
  options.max_seconds = 600;
  abf::Flattening flat;
  abf::RefineResult refined;
  double abf_cpu = 0.0, refine_cpu = 0.0;
  for (auto _ : state) {
    const double t0 = process_cpu_seconds();
    flat = abf::flatten(mesh);
    const double t1 = process_cpu_seconds();
    refined = abf::refine_lengths(mesh, flat.UV, options, flat.vertex_rank);
    refine_cpu = process_cpu_seconds() - t1;
    abf_cpu = t1 - t0;
    benchmark::DoNotOptimize(refined.UV.data());
  }
  const double abf_s = flat.seconds_solve + flat.seconds_layout;
  state.counters["faces"] = mesh.num_faces();
  state.counters["abf_s"] = abf_s;
  state.counters["refine_s"] = refined.seconds;
  state.counters["refine_over_abf"] = refined.seconds / abf_s;
  state.counters["abf_cpu_s"] = abf_cpu;
  state.counters["refine_cpu_s"] = refine_cpu;
  state.counters["refine_over_abf_cpu"] = refine_cpu / abf_cpu;
  state.counters["iterations"] = refined.iterations;
  state.counters["energy_before"] = refined.energy_before;
  state.counters["energy_after"] = refined.energy_after;
  state.counters["flipped_after"] = refined.flipped_after;
  state.SetLabel(abf::to_string(refined.termination));
}

}  // namespace

// 224^2 * 2 = 100,352 faces; 707^2 * 2 = 999,698 faces.
BENCHMARK(BM_FlattenThenRefine)->Arg(224)->Arg(707)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

int main(int argc, char** argv) {
  pipeline::tune_process();  // as the texflat program does
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
