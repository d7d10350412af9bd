#include "tests/support/data.h"

#include <algorithm>
#include <map>

namespace fs = std::filesystem;

namespace test_support {

fs::path data_dir() { return fs::path(TEXFLAT_SOURCE_DIR) / "data"; }

fs::path shared_dir() { return fs::path(TEXFLAT_SHARED_DIR); }

fs::path data_file(const std::string& rel) {
  const fs::path own = data_dir() / rel;
  if (fs::exists(own)) return own;
  const fs::path shared = shared_dir() / "data" / rel;
  return fs::exists(shared) ? shared : own;
}

namespace {

// Adds the matching files below root to `found` by relative path, keeping entries already there.
void collect(const fs::path& root, const std::vector<std::string>& extensions, bool recursive,
             std::map<fs::path, fs::path>& found) {
  if (!fs::is_directory(root)) return;
  const auto add = [&](const fs::directory_entry& entry) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) return;
    found.emplace(fs::relative(entry.path(), root), entry.path());
  };
  if (recursive) {
    for (const auto& entry : fs::recursive_directory_iterator(root)) add(entry);
  } else {
    for (const auto& entry : fs::directory_iterator(root)) add(entry);
  }
}

}  // namespace

std::vector<fs::path> data_files(const std::string& folder, const std::vector<std::string>& extensions,
                                 bool recursive) {
  std::map<fs::path, fs::path> found;  // relative path -> file, data/ first
  collect(data_dir() / folder, extensions, recursive, found);
  collect(shared_dir() / "data" / folder, extensions, recursive, found);
  std::vector<fs::path> out;
  for (const auto& [rel, file] : found) out.push_back(file);
  return out;
}

std::optional<fs::path> shared_tool(const std::string& name) {
  const fs::path tool = shared_dir() / "tools" / name;
  if (!fs::exists(tool)) return std::nullopt;
  return tool;
}

}  // namespace test_support
