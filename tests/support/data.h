#pragma once
// Where tests and benchmarks find their files: data/ of the repository first (the models and
// bad inputs the tests need, data/README.md), then TEXFLAT_SHARED_DIR/data/ (../shared beside
// the repository by default), an optional larger corpus.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace test_support {

std::filesystem::path data_dir();    // <repository>/data
std::filesystem::path shared_dir();  // TEXFLAT_SHARED_DIR; may not exist

// data/<rel> when it exists, else TEXFLAT_SHARED_DIR/data/<rel> when that exists, else
// data/<rel> (so that a test's message names the repository's path). rel: e.g. "models/cow.obj".
std::filesystem::path data_file(const std::string& rel);
inline std::filesystem::path model_file(const std::string& name) { return data_file("models/" + name); }

// The files below data/<folder> whose extension is one of `extensions` (".off", ...), and
// those that only TEXFLAT_SHARED_DIR/data/<folder> holds, sorted by their path relative to
// <folder>. recursive = false: the folder's own files only.
std::vector<std::filesystem::path> data_files(const std::string& folder, const std::vector<std::string>& extensions,
                                              bool recursive = true);

// The shared tool `name` (e.g. "uveval/uveval") of TEXFLAT_SHARED_DIR/tools/, when present.
std::optional<std::filesystem::path> shared_tool(const std::string& name);

}  // namespace test_support
