#include "pipeline/batch.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "seams/mesh/errors.h"

namespace pipeline {
namespace {

namespace fs = std::filesystem;

BatchEntry process(const fs::path& input, const fs::path& output, const BatchOptions& options) {
  BatchEntry entry;
  entry.input = input;
  entry.output = output;
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  if (!options.force && fs::exists(output, ec) && fs::exists(input, ec) &&
      fs::last_write_time(output, ec) >= fs::last_write_time(input, ec)) {
    entry.status = BatchStatus::skipped_up_to_date;
    return entry;
  }
  try {
    const io::Model model = io::load_model(input);
    const RunResult r = run(model, options.run);
    WriteResultOptions write = options.write;
    write.replace = true;  // missing, out of date or --force: decided above (inputs stay protected)
    write_result(model, r, output, write);
    entry.status = BatchStatus::done;
    entry.faces = r.prepared.surface.num_faces();
    entry.charts = r.packing.charts;
    entry.seam_edges = r.cut.seams.seam_edges;
    entry.angle_distortion_mean = r.metrics.angle_distortion_mean;
    entry.stretch_l2 = r.metrics.stretch_l2;
    entry.bake = r.bake;
  } catch (const std::exception& e) {
    entry.status = BatchStatus::failed;
    entry.error = e.what();
  }
  entry.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return entry;
}

}  // namespace

std::string to_string(BatchStatus status) {
  switch (status) {
    case BatchStatus::done: return "done";
    case BatchStatus::skipped_up_to_date: return "up to date";
    case BatchStatus::failed: return "failed";
  }
  return "unknown";
}

std::vector<BatchEntry> run_batch(const std::vector<fs::path>& inputs, const BatchOptions& options) {
  if (options.jobs < 1) throw mesh::InvalidInput("run_batch: jobs must be at least 1");
  fs::create_directories(options.output_dir);
  // Two inputs with one stem would overwrite each other's output: refuse up front.
  std::set<fs::path> outputs;
  std::vector<fs::path> output_of;
  for (const fs::path& in : inputs) {
    const fs::path out = options.output_dir / (in.stem().string() + ".glb");
    if (!outputs.insert(out).second) throw mesh::InvalidInput("batch: two inputs would both write " + out.string());
    output_of.push_back(out);
  }
  std::vector<BatchEntry> entries(inputs.size());
  std::atomic<size_t> next{0};
  std::mutex ended_mutex;
  int ended = 0;
  const auto worker = [&] {
    for (size_t i; (i = next++) < inputs.size();) {
      entries[i] = process(inputs[i], output_of[i], options);
      if (!options.on_entry) continue;
      const std::lock_guard<std::mutex> lock(ended_mutex);
      options.on_entry(entries[i], ++ended, static_cast<int>(inputs.size()));
    }
  };
  std::vector<std::thread> threads;
  const int n = std::min<int>(options.jobs, static_cast<int>(std::max<size_t>(inputs.size(), 1)));
  for (int t = 1; t < n; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return entries;
}

}  // namespace pipeline
