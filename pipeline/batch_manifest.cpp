#include "pipeline/batch_manifest.h"

#include <openssl/evp.h>

#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "seams/mesh/errors.h"
#include "texture/io/read_regular_file.h"
#include "texture/io/safe_output.h"

namespace pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void bad_line(const fs::path& manifest, int line, const std::string& problem) {
  throw mesh::InvalidInput(manifest.string() + ":" + std::to_string(line) + ": " + problem);
}

// The line's own options, checked, into `asset` and its canonical text.
void read_asset_options(const json& j, const fs::path& manifest, ManifestAsset& asset) {
  json own = json::object();
  try {
    if (j.contains("bake")) asset.bake = parse_bake_mode(j.at("bake").get<std::string>(), "bake");
    if (j.contains("resolution")) {
      asset.resolution = j.at("resolution").get<int>();
      if (*asset.resolution < 64 || *asset.resolution > 16384) bad_line(manifest, asset.line, "resolution must be in 64 .. 16384");
    }
    if (j.contains("max_distortion")) {
      asset.max_distortion = j.at("max_distortion").get<double>();
      if (*asset.max_distortion != 0 && *asset.max_distortion <= 4) bad_line(manifest, asset.line, "max_distortion must be 0 or above 4");
    }
  } catch (const json::exception& e) {
    bad_line(manifest, asset.line, std::string("bad value: ") + e.what());
  } catch (const mesh::InvalidInput& e) {
    if (std::string(e.what()).rfind(manifest.string(), 0) == 0) throw;
    bad_line(manifest, asset.line, e.what());
  }
  for (const char* key : {"bake", "resolution", "max_distortion"})
    if (j.contains(key)) own[key] = j[key];
  asset.options = own.dump();  // nlohmann's objects are sorted by key: canonical
}

ManifestAsset read_asset(const std::string& text, const fs::path& manifest, int line) {
  ManifestAsset asset;
  asset.line = line;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    bad_line(manifest, line, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) bad_line(manifest, line, "not a JSON object");
  for (const auto& [key, value] : j.items())
    if (key != "input" && key != "output" && key != "bake" && key != "resolution" && key != "max_distortion")
      bad_line(manifest, line, "unknown key '" + key + "'");
  if (!j.contains("input") || !j["input"].is_string() || j["input"].get<std::string>().empty())
    bad_line(manifest, line, "'input' must be a non-empty string");
  const fs::path input = j["input"].get<std::string>();
  asset.input = input.is_absolute() ? input : (manifest.parent_path() / input).lexically_normal();
  asset.output = input.stem().string() + ".glb";
  if (j.contains("output")) {
    if (!j["output"].is_string()) bad_line(manifest, line, "'output' must be a string");
    asset.output = fs::path(j["output"].get<std::string>()).lexically_normal();
    if (asset.output.is_absolute() || asset.output.empty() || *asset.output.begin() == "..")
      bad_line(manifest, line, "'output' must be a relative path inside the output folder");
  }
  read_asset_options(j, manifest, asset);
  return asset;
}

}  // namespace

std::vector<ManifestAsset> read_manifest(const fs::path& manifest) {
  std::ifstream in(manifest);
  if (!in) throw mesh::InvalidInput(manifest.string() + ": cannot open the manifest");
  std::vector<ManifestAsset> assets;
  std::map<fs::path, int> writer;  // output -> line: two assets never write one output
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    assets.push_back(read_asset(text, manifest, line));
    const auto [it, added] = writer.emplace(assets.back().output, line);
    if (!added)
      bad_line(manifest, line, "output " + assets.back().output.string() + " is also line " + std::to_string(it->second) + "'s");
  }
  if (assets.empty()) throw mesh::InvalidInput(manifest.string() + ": no assets in the manifest");
  return assets;
}

Shard parse_shard(const std::string& text) {
  Shard shard;
  char slash = 0, rest = 0;
  std::istringstream in(text);
  if (!(in >> shard.index >> slash >> shard.count) || slash != '/' || (in >> rest) || shard.count < 1 ||
      shard.index < 0 || shard.index >= shard.count)
    throw mesh::InvalidInput("--shard: '" + text + "' is not I/N with 0 <= I < N");
  return shard;
}

std::string shard_name(const Shard& shard) {
  return std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
}

std::vector<size_t> shard_positions(size_t assets, const Shard& shard) {
  std::vector<size_t> positions;
  for (size_t p = static_cast<size_t>(shard.index); p < assets; p += static_cast<size_t>(shard.count))
    positions.push_back(p);
  return positions;
}

RunOptions asset_run_options(const RunOptions& defaults, const ManifestAsset& asset) {
  RunOptions options = defaults;
  if (asset.bake) options.bake = *asset.bake;
  if (asset.resolution) options.pack.resolution = *asset.resolution;
  if (asset.max_distortion) options.max_distortion = *asset.max_distortion;
  return options;
}

std::string sha256_file(const fs::path& file) {
  const io::ReadFileResult read = io::read_regular_file(file);
  if (read.status != io::ReadFileStatus::kOk) throw mesh::IoError(file.string() + ": cannot read the input: " + read.message);
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  EVP_DigestUpdate(ctx, read.bytes.data(), read.bytes.size());
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  EVP_DigestFinal_ex(ctx, digest, &size);
  EVP_MD_CTX_free(ctx);
  std::ostringstream hex;
  for (unsigned int i = 0; i < size; ++i) hex << std::hex << std::setw(2) << std::setfill('0') << int(digest[i]);
  return hex.str();
}

fs::path record_path(const fs::path& output_dir, const fs::path& output) {
  return output_dir / "records" / (output.generic_string() + ".json");
}

fs::path thumbnail_path(const fs::path& output_dir, const fs::path& output) {
  return output_dir / "thumbnails" / (output.generic_string() + ".png");
}

std::optional<AssetRecord> read_record(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const json j = json::parse(in);
    return AssetRecord{j.at("input_sha256").get<std::string>(), j.at("texflat_version").get<std::string>(),
                       j.at("options").get<std::string>(), j.at("metrics").dump(),
                       j.value("inputs", std::vector<std::pair<std::string, std::string>>{})};
  } catch (const json::exception&) {
    return std::nullopt;  // a record from elsewhere or damaged: the asset is redone
  }
}

void write_record(const fs::path& file, const AssetRecord& record) {
  const json j = {{"input_sha256", record.input_sha256}, {"texflat_version", record.version},
                  {"options", record.options}, {"metrics", json::parse(record.metrics)}, {"inputs", record.inputs}};
  fs::create_directories(file.parent_path());
  io::write_file_safely(file, j.dump(1) + "\n", {true, {}}, "batch record");
}

bool up_to_date(const fs::path& output, const std::optional<AssetRecord>& record, const AssetRecord& wanted) {
  std::error_code ec;
  if (!(record && fs::is_regular_file(output, ec) && record->input_sha256 == wanted.input_sha256 &&
        record->version == wanted.version && record->options == wanted.options))
    return false;
  for (const auto& [file, sha] : record->inputs) {
    try {
      if (sha256_file(file) != sha) return false;
    } catch (const mesh::IoError&) {
      return false;  // gone or unreadable: the asset is redone (and reports why)
    }
  }
  return true;
}

std::string to_string(AssetStatus status) {
  switch (status) {
    case AssetStatus::done: return "done";
    case AssetStatus::skipped: return "skipped";
    case AssetStatus::failed: return "failed";
    case AssetStatus::timed_out: return "timed_out";
    case AssetStatus::killed: return "killed";
  }
  return "unknown";
}

std::string result_line(const AssetResult& r, const Shard& shard) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  json j = {{"line", r.asset.line}, {"input", r.asset.input.string()}, {"output", r.asset.output.generic_string()},
            {"shard", shard_name(shard)}, {"status", to_string(r.status)}, {"exit_code", r.exit_code},
            {"seconds", r.seconds}, {"peak_memory_mb", r.peak_memory_mb},
            {"metrics", json::parse(r.metrics, nullptr, false)},
            {"finished_at", std::chrono::duration<double>(now).count()}};
  if (!r.error.empty()) j["error"] = r.error;
  return j.dump();
}

}  // namespace pipeline
