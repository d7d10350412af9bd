#include "pipeline/batch.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <map>
#include <mutex>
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
    fs::create_directories(output.parent_path());
    write_result(model, r, output, write);
    entry.status = BatchStatus::done;
    entry.summary = summarize(model, r);
  } catch (const std::exception& e) {
    entry.status = BatchStatus::failed;
    entry.error = e.what();
  }
  entry.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return entry;
}

bool is_model_file(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".glb" || ext == ".gltf" || ext == ".obj" || ext == ".ply" || ext == ".off";
}

// Whether `path` is `folder` or lies below it (both as they resolve now).
bool inside(const fs::path& path, const fs::path& folder) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec), f = fs::weakly_canonical(folder, ec);
  const auto [end, _] = std::mismatch(f.begin(), f.end(), p.begin(), p.end());
  return end == f.end();
}

// The models below `folder`, sorted by relative path, outputs at those paths as .glb.
std::vector<BatchInput> folder_inputs(const fs::path& folder, const fs::path& output_dir) {
  std::vector<BatchInput> found;
  for (auto it = fs::recursive_directory_iterator(folder); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && inside(it->path(), output_dir)) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file() || !is_model_file(it->path())) continue;
    const fs::path rel = it->path().lexically_relative(folder);
    found.push_back({it->path(), fs::path(rel).replace_extension(".glb")});
  }
  std::sort(found.begin(), found.end(),
            [](const BatchInput& a, const BatchInput& b) { return a.input.generic_string() < b.input.generic_string(); });
  if (found.empty()) throw mesh::InvalidInput("batch: " + folder.string() + ": no .glb .gltf .obj .ply or .off file in the folder");
  return found;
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

std::vector<BatchInput> batch_inputs(const std::vector<fs::path>& args, const fs::path& output_dir) {
  std::vector<BatchInput> inputs;
  for (const fs::path& arg : args) {
    std::error_code ec;
    if (!fs::is_directory(arg, ec)) {
      inputs.push_back({arg, arg.stem().string() + ".glb"});
      continue;
    }
    const std::vector<BatchInput> below = folder_inputs(arg, output_dir);
    inputs.insert(inputs.end(), below.begin(), below.end());
  }
  // Two inputs with one output would overwrite each other's: refused up front.
  std::map<fs::path, fs::path> writer;
  for (const BatchInput& in : inputs) {
    const fs::path out = (output_dir / in.output).lexically_normal();
    const auto [it, added] = writer.emplace(out, in.input);
    if (!added)
      throw mesh::InvalidInput("batch: " + it->second.string() + " and " + in.input.string() + " would both write " +
                               out.string());
  }
  return inputs;
}

std::vector<BatchEntry> run_batch(const std::vector<BatchInput>& inputs, const BatchOptions& options) {
  if (options.jobs < 1) throw mesh::InvalidInput("run_batch: jobs must be at least 1");
  fs::create_directories(options.output_dir);
  std::vector<BatchEntry> entries(inputs.size());
  std::atomic<size_t> next{0};
  std::mutex ended_mutex;
  int ended = 0;
  const auto worker = [&] {
    for (size_t i; (i = next++) < inputs.size();) {
      entries[i] = process(inputs[i].input, options.output_dir / inputs[i].output, options);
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
