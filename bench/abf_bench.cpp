// ABF++ and LSCM on generated disks (10K / 100K / 1M faces: bumpy height field and
// hemisphere, the meshes of ../shared/BASELINES.md) and on the shared models cut by the
// seams stage, in one run. Counters: faces, Newton steps, numeric factorizations, solve and
// layout seconds (wall), process CPU seconds (cpu_s, all threads), mean angle error (degrees, as tools/uveval), flips, peak RSS (MB, whole
// process so far: run one size alone with --benchmark_filter to read its own peak).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "abf/flatten.h"
#include "abf/flatten_angles.h"
#include "abf/lscm.h"
#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/repair.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/weld.h"
#include "pipeline/tune_process.h"
#include "tests/support/data.h"
#include "texture/io/load_model.h"

namespace {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// CPU seconds of the whole process (all threads, user + system): robust to a loaded machine
// where wall time is not.
double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double mean_angle_error_degrees(const mesh::TriMesh& m, const Eigen::MatrixXd& UV) {
  const Eigen::VectorXd a3 = mesh::corner_angles(m);
  double sum = 0.0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      sum += std::abs(mesh::angle_at_2d(UV.row(m.F(f, k)).transpose(), UV.row(m.F(f, (k + 1) % 3)).transpose(),
                                         UV.row(m.F(f, (k + 2) % 3)).transpose()) -
                      a3(3 * f + k));
  return sum / (3.0 * m.num_faces()) * 180.0 / mesh::kPi;
}

// Generated disks, built once per size. kind 0: bumpy grid, 1: hemisphere.
const mesh::TriMesh& generated(int kind, int faces) {
  static std::map<std::pair<int, int>, mesh::TriMesh> cache;
  auto it = cache.find({kind, faces});
  if (it != cache.end()) return it->second;
  mesh::TriMesh m;
  if (kind == 0) {
    const int n = static_cast<int>(std::lround(std::sqrt(faces / 2.0)));
    m = mesh::make_grid(n, n, 0.1, 3);
  } else {
    const int rings = static_cast<int>(std::lround(std::sqrt(faces / 4.0)));
    m = mesh::make_hemisphere(rings, 2 * rings);
  }
  return cache.emplace(std::make_pair(kind, faces), std::move(m)).first->second;
}

void report(benchmark::State& state, const mesh::TriMesh& m, const abf::Flattening& r, abf::Method method) {
  state.counters["faces"] = m.num_faces();
  state.counters["charts"] = r.components;
  int steps = 0;
  for (int it : r.iterations) steps = std::max(steps, it);
  state.counters["newton_steps"] = steps;
  state.counters["solve_s"] = r.seconds_solve;
  state.counters["layout_s"] = r.seconds_layout;
  state.counters["angle_err_deg"] = mean_angle_error_degrees(m, r.UV);
  state.counters["flips"] = r.flipped_triangles;
  state.counters["fallbacks"] = method == abf::Method::abf ? static_cast<double>(std::count(
                                   r.component_method.begin(), r.component_method.end(), abf::Method::lscm))
                                                          : 0.0;
  state.counters["peak_rss_mb"] = peak_rss_mb();
}

void run(benchmark::State& state, const mesh::TriMesh& m, abf::Method method) {
  abf::AbfOptions options;
  options.method = method;
  abf::Flattening r;
  double cpu = 0.0;
  for (auto _ : state) {
    const double before = process_cpu_seconds();
    r = abf::flatten(m, options);
    cpu += process_cpu_seconds() - before;
    benchmark::DoNotOptimize(r.UV.data());
  }
  report(state, m, r, method);
  state.counters["cpu_s"] = cpu / static_cast<double>(state.iterations());
}

void BM_Grid_Abf(benchmark::State& s) { run(s, generated(0, static_cast<int>(s.range(0))), abf::Method::abf); }
void BM_Grid_Lscm(benchmark::State& s) { run(s, generated(0, static_cast<int>(s.range(0))), abf::Method::lscm); }
void BM_Hemisphere_Abf(benchmark::State& s) { run(s, generated(1, static_cast<int>(s.range(0))), abf::Method::abf); }
void BM_Hemisphere_Lscm(benchmark::State& s) { run(s, generated(1, static_cast<int>(s.range(0))), abf::Method::lscm); }

// The angle solve alone, strict ABF++ (one factorization per Newton step) versus reuse.
void BM_Grid_AnglesStrict(benchmark::State& state) {
  const mesh::TriMesh& m = generated(0, static_cast<int>(state.range(0)));
  const mesh::EdgeTopology topo = mesh::build_edge_topology(m.F, m.num_vertices());
  abf::AbfOptions options;
  options.reuse_factorization = state.range(1) != 0;
  abf::AnglesResult r;
  double cpu = 0.0;
  for (auto _ : state) {
    const double before = process_cpu_seconds();
    r = abf::flatten_angles(m, topo, options);
    cpu += process_cpu_seconds() - before;
  }
  state.counters["cpu_s"] = cpu / static_cast<double>(state.iterations());
  state.counters["faces"] = m.num_faces();
  state.counters["newton_steps"] = r.iterations;
  state.counters["factorizations"] = r.factorizations;
  state.counters["cg_iterations"] = r.cg_iterations;
  state.counters["factor_nnz_M"] = r.factor_nonzeros / 1e6;
  state.counters["solve_s"] = r.seconds;
}

#define SIZES Arg(10000)->Arg(100000)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Grid_Abf)->SIZES;
BENCHMARK(BM_Grid_Lscm)->SIZES;
BENCHMARK(BM_Hemisphere_Abf)->SIZES;
BENCHMARK(BM_Hemisphere_Lscm)->SIZES;
BENCHMARK(BM_Grid_AnglesStrict)->Args({100000, 0})->Args({100000, 1})->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The models of data/ (and ../shared), cut by the seams stage (weld, repair, compute_seams, cut_mesh).
void register_models() {
  for (const std::filesystem::path& file : test_support::data_files("models", {".off", ".obj", ".ply"}, false)) {
    for (abf::Method method : {abf::Method::abf, abf::Method::lscm}) {
      const std::string name = "BM_Model_" + abf::to_string(method) + "/" + file.stem().string();
      benchmark::RegisterBenchmark(name.c_str(), [path = file, method](benchmark::State& state) {
        static std::map<std::string, mesh::TriMesh> cut_cache;
        auto it = cut_cache.find(path.string());
        if (it == cut_cache.end()) {
          const mesh::TriMesh welded = mesh::weld(io::load_model(path).mesh).mesh;
          const mesh::TriMesh mesh = mesh::repair(welded).mesh;
          const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
          const seams::SeamResult seams_result = seams::compute_seams(mesh, topo);
          it = cut_cache.emplace(path.string(), seams::cut_mesh(mesh, topo, seams_result.is_seam_edge).mesh).first;
        }
        run(state, it->second, method);
      })->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }
}

// Wavefront OBJ of a mesh's positions and faces (Blender 3.4's glTF importer fails with
// Debian 12's numpy; its OBJ importer is C++).
void write_obj(const mesh::TriMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  for (int v = 0; v < m.num_vertices(); ++v) out << "v " << m.V(v, 0) << ' ' << m.V(v, 1) << ' ' << m.V(v, 2) << '\n';
  for (int f = 0; f < m.num_faces(); ++f)
    out << "f " << m.F(f, 0) + 1 << ' ' << m.F(f, 1) + 1 << ' ' << m.F(f, 2) + 1 << '\n';
}

// --export=DIR writes the generated disks as OBJ (no UVs) for bench/blender_compare and exits.
bool export_generated(int argc, char** argv) {
  const std::string flag = "--export=";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind(flag, 0) != 0) continue;
    const std::filesystem::path dir = arg.substr(flag.size());
    std::filesystem::create_directories(dir);
    for (int kind : {0, 1})
      for (int faces : {10000, 100000, 1000000}) {
        const std::string name = std::string(kind == 0 ? "grid" : "hemisphere") + "_" + std::to_string(faces);
        write_obj(generated(kind, faces), dir / (name + ".obj"));
      }
    return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  pipeline::tune_process();  // as the texflat program does
  if (export_generated(argc, argv)) return 0;
  register_models();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
