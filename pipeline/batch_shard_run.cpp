// run_manifest_shard: each asset in a forked child (pipeline/batch_manifest.h says why). The
// parent does no pipeline work itself, so no worker threads exist when it forks.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "pipeline/batch_manifest.h"
#include "seams/mesh/errors.h"
#include "texture/io/image_io.h"
#include "texture/io/safe_output.h"
#include "texture/io/load_model.h"

namespace pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kExitTimedOut = 124;  // timeout(1)'s

struct Child {
  size_t position = 0;
  pid_t pid = -1;
  Clock::time_point start;
  fs::path reply;  // the child's JSON reply: {"metrics": ...} or {"error": ...}
  bool timed_out = false;
};

void draw_thumbnail(const io::Model& model, const RunResult& r, const fs::path& png, const ManifestBatchOptions& options) {
  if (!options.thumbnail) return;
  try {
    fs::create_directories(png.parent_path());
    const std::vector<std::uint8_t> bytes = io::encode_image(options.thumbnail(model, r));
    io::write_file_safely(png, std::string(bytes.begin(), bytes.end()), {true, {}}, "batch thumbnail");
  } catch (const std::exception&) {
    // a picture is a convenience: the asset stands without it
  }
}

// In the child: the asset run, written, recorded; the reply file says how it went.
[[noreturn]] void child_work(const ManifestAsset& asset, const AssetRecord& wanted, const fs::path& reply,
                             const ManifestBatchOptions& options) {
  json answer;
  int code = 0;
  try {
    const auto start = Clock::now();
    const io::Model model = io::load_model(asset.input);
    const RunResult r = run(model, asset_run_options(options.run, asset));
    WriteResultOptions write = options.write;
    write.replace = true;  // not up to date (decided by the parent); inputs stay protected
    const fs::path output = options.output_dir / asset.output;
    fs::create_directories(output.parent_path());
    // A pending record first: an output is replaced later only when a record says it is ours.
    AssetRecord pending = wanted;
    pending.input_sha256 = "pending";
    write_record(record_path(options.output_dir, asset.output), pending);
    write_result(model, r, output, write);
    draw_thumbnail(model, r, thumbnail_path(options.output_dir, asset.output), options);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    AssetRecord record = wanted;
    for (const fs::path& file : model.input_files)
      if (!io::same_file(file, asset.input)) record.inputs.emplace_back(file.string(), sha256_file(file));
    record.metrics = options.metrics_json ? options.metrics_json(summarize(model, r), seconds) : "null";
    write_record(record_path(options.output_dir, asset.output), record);
    answer["metrics"] = json::parse(record.metrics);
  } catch (const std::exception& e) {
    answer["error"] = e.what();
    code = (dynamic_cast<const mesh::InvalidInput*>(&e) || dynamic_cast<const mesh::IoError*>(&e)) ? 2 : 1;
  }
  std::ofstream(reply) << answer.dump();
  ::_exit(code);
}

// The result of an asset that needs no child: up to date, or its input unreadable.
std::optional<AssetResult> settled_before_run(const ManifestAsset& asset, AssetRecord& wanted,
                                              const ManifestBatchOptions& options) {
  AssetResult result;
  result.asset = asset;
  try {
    wanted.input_sha256 = sha256_file(asset.input);
  } catch (const std::exception& e) {
    result.exit_code = 2;
    result.error = e.what();
    return result;
  }
  wanted.version = options.version;
  wanted.options = options.shared_options + " " + asset.options;
  const fs::path output = options.output_dir / asset.output, record_file = record_path(options.output_dir, asset.output);
  const auto record = read_record(record_file);
  std::error_code ec;
  if (!options.force && !fs::exists(record_file, ec) && fs::exists(output, ec)) {
    result.exit_code = 2;
    result.error = output.string() + ": exists and no batch record says texflat wrote it; --force replaces it";
    return result;
  }
  if (options.force || !up_to_date(output, record, wanted)) return std::nullopt;
  result.status = AssetStatus::skipped;
  result.metrics = record->metrics;
  return result;
}

Child start_child(size_t position, const ManifestAsset& asset, const AssetRecord& wanted, const ManifestBatchOptions& options) {
  Child child;
  child.position = position;
  child.start = Clock::now();
  child.reply = options.output_dir / "results" /
                (".reply-" + std::to_string(::getpid()) + "-" + std::to_string(asset.line) + ".json");
  fs::remove(child.reply);
  child.pid = ::fork();
  if (child.pid < 0) throw mesh::IoError("batch: cannot start a process for " + asset.input.string());
  if (child.pid == 0) child_work(asset, wanted, child.reply, options);
  return child;
}

// The ended child's result from its wait status, usage and reply.
AssetResult finish_child(const Child& child, const ManifestAsset& asset, int status, const rusage& usage) {
  AssetResult result;
  result.asset = asset;
  result.seconds = std::chrono::duration<double>(Clock::now() - child.start).count();
  result.peak_memory_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
  std::ifstream in(child.reply);
  const json reply = in ? json::parse(in, nullptr, false) : json();
  fs::remove(child.reply);
  if (child.timed_out) {
    result.status = AssetStatus::timed_out;
    result.exit_code = kExitTimedOut;
    result.error = "stopped after the asset time limit of " + std::to_string(result.seconds) + " s";
  } else if (WIFSIGNALED(status)) {
    result.status = AssetStatus::killed;
    result.exit_code = 128 + WTERMSIG(status);
    result.error = std::string("killed by signal ") + ::strsignal(WTERMSIG(status));
  } else {
    result.exit_code = WEXITSTATUS(status);
    result.status = result.exit_code == 0 ? AssetStatus::done : AssetStatus::failed;
    if (reply.is_object() && reply.contains("metrics")) result.metrics = reply["metrics"].dump();
    if (reply.is_object() && reply.contains("error")) result.error = reply["error"].get<std::string>();
    if (result.exit_code != 0 && result.error.empty()) result.error = "exited with code " + std::to_string(result.exit_code);
  }
  return result;
}

// Appends one line with a single write, so that a kill never leaves half a line behind a whole one.
void append_line(int fd, const std::string& line, const fs::path& file) {
  const std::string text = line + "\n";
  if (::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
    throw mesh::IoError(file.string() + ": cannot append the result");
}

// Polls the children: the ended ones are finished into `results`, the ones past the time
// limit killed (and finished on a later poll).
template <typename OnEnd>
void poll_children(std::vector<Child>& running, const ManifestBatchOptions& options, OnEnd on_end) {
  for (size_t k = 0; k < running.size();) {
    Child& child = running[k];
    int status = 0;
    rusage usage{};
    if (::wait4(child.pid, &status, WNOHANG, &usage) == child.pid) {
      on_end(child, status, usage);
      running.erase(running.begin() + static_cast<long>(k));
      continue;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - child.start).count();
    if (options.asset_timeout > 0 && elapsed > options.asset_timeout && !child.timed_out) {
      child.timed_out = true;
      ::kill(child.pid, SIGKILL);
    }
    ++k;
  }
}

}  // namespace

std::vector<AssetResult> run_manifest_shard(const std::vector<ManifestAsset>& assets, const ManifestBatchOptions& options) {
  if (options.jobs < 1) throw mesh::InvalidInput("run_manifest_shard: jobs must be at least 1");
  const std::vector<size_t> mine = shard_positions(assets.size(), options.shard);
  const fs::path results_file = options.output_dir / "results" / (shard_name(options.shard) + ".jsonl");
  fs::create_directories(results_file.parent_path());
  const int fd = ::open(results_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw mesh::IoError(results_file.string() + ": cannot open the results file");
  std::vector<AssetResult> results(assets.size());
  int ended = 0;
  const auto record = [&](size_t position, AssetResult result) {
    append_line(fd, result_line(result, options.shard), results_file);
    results[position] = std::move(result);
    if (options.on_result) options.on_result(results[position], ++ended, static_cast<int>(mine.size()));
  };
  std::vector<Child> running;
  size_t next = 0;
  while (next < mine.size() || !running.empty()) {
    while (next < mine.size() && static_cast<int>(running.size()) < options.jobs) {
      const size_t position = mine[next++];
      AssetRecord wanted;
      if (auto settled = settled_before_run(assets[position], wanted, options)) record(position, std::move(*settled));
      else running.push_back(start_child(position, assets[position], wanted, options));
    }
    poll_children(running, options, [&](const Child& child, int status, const rusage& usage) {
      record(child.position, finish_child(child, assets[child.position], status, usage));
    });
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::close(fd);
  std::vector<AssetResult> in_shard;
  for (size_t p : mine) in_shard.push_back(std::move(results[p]));
  return in_shard;
}

}  // namespace pipeline
