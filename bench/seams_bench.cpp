// Seams stage timings (issue 3): the whole stage (curvature, selection, Steiner tree,
// cut loops, cut) at 10K, 100K and 1M faces, and the fast tree against the paper's
// literal all-pairs Dijkstra + Kruskal on the cow, side by side in one run.
// Topology is built once outside the timed loop (it is the stage's input).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <map>

#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"
#include "tests/seams/seams_test_models.h"

namespace {

using mesh::TriMesh;

struct Input {
  TriMesh mesh;
  mesh::EdgeTopology topo;
};

Input prepare(TriMesh m) {
  Input in{std::move(m), {}};
  in.topo = mesh::build_edge_topology(in.mesh.F, in.mesh.num_vertices());
  return in;
}

void run_stage(benchmark::State& state, const Input& in, const seams::SeamOptions& options) {
  seams::SeamResult last;
  double select = 0, tree = 0, cut = 0;
  for (auto _ : state) {
    last = seams::compute_seams(in.mesh, in.topo, options);
    const auto t = std::chrono::steady_clock::now();
    seams::CutMesh cm = seams::cut_mesh(in.mesh, in.topo, last.is_seam_edge);
    cut += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    benchmark::DoNotOptimize(cm.mesh.F.data());
    select += last.seconds_select;
    tree += last.seconds_tree;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["faces"] = in.mesh.num_faces();
  state.counters["selected"] = last.selected_nodes;
  state.counters["terminals"] = last.terminals;
  state.counters["seam_edges"] = last.seam_edges;
  state.counters["s_select"] = select / n;
  state.counters["s_tree"] = tree / n;
  state.counters["s_cut"] = cut / n;
}

void BM_StageBumpyGrid(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  static std::map<int, Input> cache;
  if (!cache.count(n)) cache.emplace(n, prepare(mesh::make_grid(n, n, 0.1, 3)));
  run_stage(state, cache.at(n), {});
}
// 10,082 / 100,352 / 999,698 faces.
BENCHMARK(BM_StageBumpyGrid)->Arg(71)->Arg(224)->Arg(707)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_StageSpikySphere(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  static std::map<int, Input> cache;
  if (!cache.count(s)) cache.emplace(s, prepare(mesh::make_spiky_sphere(s)));
  run_stage(state, cache.at(s), {});
}
BENCHMARK(BM_StageSpikySphere)->Arg(5)->Arg(6)->Arg(8)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_StageIcosphere(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  static std::map<int, Input> cache;
  if (!cache.count(s)) cache.emplace(s, prepare(mesh::make_icosphere(s)));
  run_stage(state, cache.at(s), {});
}
BENCHMARK(BM_StageIcosphere)->Arg(5)->Arg(6)->Arg(8)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_StageTorus(benchmark::State& state) {  // genus 1: the cut loops' cost
  const int n = static_cast<int>(state.range(0));
  static std::map<int, Input> cache;
  if (!cache.count(n)) cache.emplace(n, prepare(mesh::make_torus(n, 2 * n)));
  run_stage(state, cache.at(n), {});
}
BENCHMARK(BM_StageTorus)->Arg(50)->Arg(160)->Arg(500)->Unit(benchmark::kMillisecond)->Iterations(3);

const Input& cow() {
  static const Input in = [] {
    return prepare(seams_test::load_clean(test_support::model_file("cow.obj").string()));
  }();
  return in;
}

void BM_CowFast(benchmark::State& state) { run_stage(state, cow(), {}); }
BENCHMARK(BM_CowFast)->Unit(benchmark::kMillisecond);

void BM_CowReference(benchmark::State& state) {
  seams::SeamOptions o;
  o.reference_algorithm = true;
  run_stage(state, cow(), o);
}
BENCHMARK(BM_CowReference)->Unit(benchmark::kMillisecond);

void BM_Topology(benchmark::State& state) {  // the stage's input, for scale
  const TriMesh m = mesh::make_grid(707, 707, 0.1, 3);
  for (auto _ : state) {
    mesh::EdgeTopology t = mesh::build_edge_topology(m.F, m.num_vertices());
    benchmark::DoNotOptimize(t.EV.data());
  }
  state.counters["faces"] = m.num_faces();
}
BENCHMARK(BM_Topology)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
