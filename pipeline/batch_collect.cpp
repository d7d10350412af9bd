#include "pipeline/batch_collect.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/batch_manifest.h"
#include "seams/mesh/errors.h"
#include "texture/io/safe_output.h"

namespace pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Latest {
  json record;
  double finished_at = -1;
};

// Every results file's lines, the latest per output.
std::map<std::string, Latest> latest_results(const fs::path& results_dir, int& unreadable) {
  std::map<std::string, Latest> latest;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(results_dir))
    if (e.is_regular_file() && e.path().extension() == ".jsonl") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    std::ifstream in(file);
    for (std::string text; std::getline(in, text);) {
      const json j = json::parse(text, nullptr, false);
      if (!j.is_object() || !j.contains("output") || !j.contains("finished_at")) {
        ++unreadable;
        continue;
      }
      Latest& l = latest[j["output"].get<std::string>()];
      if (j["finished_at"].get<double>() >= l.finished_at) l = {j, j["finished_at"].get<double>()};
    }
  }
  return latest;
}

CollectedAsset collected(const json& j) {
  CollectedAsset a;
  a.line = j.value("line", 0);
  a.input = j.value("input", "");
  a.output = j.value("output", "");
  a.status = j.value("status", "");
  a.error = j.value("error", "");
  a.shard = j.value("shard", "");
  a.exit_code = j.value("exit_code", 0);
  a.seconds = j.value("seconds", 0.0);
  a.peak_memory_mb = j.value("peak_memory_mb", 0.0);
  a.metrics = j.contains("metrics") ? j["metrics"].dump() : "null";
  return a;
}

void count(CollectResult& r, const CollectedAsset& a) {
  ++r.total;
  r.done += a.status == "done";
  r.skipped += a.status == "skipped";
  r.failed += a.status == "failed";
  r.timed_out += a.status == "timed_out";
  r.killed += a.status == "killed";
  r.missing += a.status == "missing";
  r.seconds += a.seconds;
  r.peak_memory_mb = std::max(r.peak_memory_mb, a.peak_memory_mb);
}

bool succeeded(const CollectedAsset& a) { return a.status == "done" || a.status == "skipped"; }

json summary_json(const CollectResult& r) {
  json assets = json::array();
  for (const CollectedAsset& a : r.assets) {
    json j = {{"line", a.line}, {"input", a.input}, {"output", a.output}, {"status", a.status},
              {"exit_code", a.exit_code}, {"shard", a.shard}, {"seconds", a.seconds},
              {"peak_memory_mb", a.peak_memory_mb}, {"metrics", json::parse(a.metrics)}};
    if (!a.error.empty()) j["error"] = a.error;
    if (!a.thumbnail.empty()) j["thumbnail"] = a.thumbnail;
    assets.push_back(j);
  }
  return {{"counts", {{"total", r.total}, {"done", r.done}, {"skipped", r.skipped}, {"failed", r.failed},
                      {"timed_out", r.timed_out}, {"killed", r.killed}, {"missing", r.missing}}},
          {"unreadable_lines", r.unreadable_lines}, {"seconds", r.seconds}, {"peak_memory_mb", r.peak_memory_mb},
          {"assets", assets}};
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string summary_md(const CollectResult& r) {
  std::ostringstream md;
  md << "# texflat batch\n\n" << counts_line(r) << "; " << fixed(r.seconds, 1) << " s of runs, peak "
     << fixed(r.peak_memory_mb, 0) << " MB.\n\n| line | input | output | status | seconds | peak MB | error |\n"
     << "|---:|---|---|---|---:|---:|---|\n";
  for (const CollectedAsset& a : r.assets) {
    std::string error = a.error;
    std::replace(error.begin(), error.end(), '\n', ' ');
    std::replace(error.begin(), error.end(), '|', '/');
    md << "| " << a.line << " | " << a.input << " | " << a.output << " | " << a.status << " | " << fixed(a.seconds, 2)
       << " | " << fixed(a.peak_memory_mb, 0) << " | " << error << " |\n";
  }
  return md.str();
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string index_html(const CollectResult& r) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>texflat batch</title><style>"
       "body{font-family:sans-serif}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px}"
       ".bad{background:#fdd}img{width:128px}</style></head><body>\n<h1>texflat batch</h1>\n<p>"
    << html_escape(counts_line(r))
    << "</p>\n<table>\n<tr><th>picture</th><th>line</th><th>input</th><th>status</th><th>seconds</th><th>peak MB</th>"
       "<th>error</th></tr>\n";
  for (const CollectedAsset& a : r.assets) {
    h << "<tr" << (succeeded(a) ? "" : " class=\"bad\"") << "><td>";
    if (!a.thumbnail.empty()) h << "<img src=\"" << html_escape(a.thumbnail) << "\" alt=\"\">";
    else if (succeeded(a)) h << "<a href=\"" << html_escape(a.output) << "\">" << html_escape(a.output) << "</a>";
    h << "</td><td>" << a.line << "</td><td>" << html_escape(a.input) << "</td><td>" << a.status << "</td><td>"
      << fixed(a.seconds, 2) << "</td><td>" << fixed(a.peak_memory_mb, 0) << "</td><td>" << html_escape(a.error)
      << "</td></tr>\n";
  }
  h << "</table>\n</body></html>\n";
  return h.str();
}

// The manifest's assets without any result, as "missing".
void add_missing(const fs::path& manifest, std::map<std::string, Latest>& latest) {
  for (const ManifestAsset& asset : read_manifest(manifest)) {
    const std::string output = asset.output.generic_string();
    if (latest.count(output)) continue;
    latest[output].record = {{"line", asset.line}, {"input", asset.input.string()}, {"output", output},
                             {"status", "missing"}, {"exit_code", 0}, {"error", "no result: not run yet"}};
  }
}

void add_thumbnail(const fs::path& output_dir, CollectedAsset& a) {
  std::error_code ec;
  const fs::path png = thumbnail_path(output_dir, a.output);
  if (succeeded(a) && fs::is_regular_file(png, ec)) a.thumbnail = png.lexically_relative(output_dir).generic_string();
}

}  // namespace

std::string counts_line(const CollectResult& r) {
  return std::to_string(r.total) + " assets: " + std::to_string(r.done) + " done, " + std::to_string(r.skipped) +
         " up to date, " + std::to_string(r.failed) + " failed, " + std::to_string(r.timed_out) + " timed out, " +
         std::to_string(r.killed) + " killed, " + std::to_string(r.missing) + " missing";
}

CollectResult collect_results(const CollectOptions& options) {
  const fs::path results_dir = options.output_dir / "results";
  std::error_code ec;
  if (!fs::is_directory(results_dir, ec))
    throw mesh::InvalidInput("batch --collect: " + results_dir.string() + ": no results folder (no shard has run)");
  CollectResult r;
  std::map<std::string, Latest> latest = latest_results(results_dir, r.unreadable_lines);
  if (!options.manifest.empty()) add_missing(options.manifest, latest);
  for (const auto& [output, l] : latest) {
    r.assets.push_back(collected(l.record));
    add_thumbnail(options.output_dir, r.assets.back());
    count(r, r.assets.back());
  }
  std::stable_sort(r.assets.begin(), r.assets.end(), [](const CollectedAsset& a, const CollectedAsset& b) {
    if (succeeded(a) != succeeded(b)) return !succeeded(a);
    return a.line < b.line;
  });
  return r;
}

void write_collected(const CollectResult& result, const fs::path& output_dir) {
  const io::OutputPolicy replace{true, {}};
  io::write_file_safely(output_dir / "summary.json", summary_json(result).dump(2) + "\n", replace, "batch collect");
  io::write_file_safely(output_dir / "summary.md", summary_md(result), replace, "batch collect");
  io::write_file_safely(output_dir / "index.html", index_html(result), replace, "batch collect");
}

}  // namespace pipeline
