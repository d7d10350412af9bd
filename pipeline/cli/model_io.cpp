#include "pipeline/cli/model_io.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <iterator>
#include <vector>

#include "seams/mesh/errors.h"
#include "texture/io/read_regular_file.h"

namespace cli {
namespace {

namespace fs = std::filesystem;

// A folder only this process uses, removed with what it holds when the object goes.
class PrivateFolder {
 public:
  PrivateFolder() {
    std::string pattern = (fs::temp_directory_path() / "texflat_stdout_XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw mesh::IoError(std::string("stdout: no temporary folder: ") + std::strerror(errno));
    path_ = pattern;
  }
  ~PrivateFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  PrivateFolder(const PrivateFolder&) = delete;
  PrivateFolder& operator=(const PrivateFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

void InputFlags::add(CLI::App* cmd) {
  cmd->add_option("--input-format", format, "Format of a model read from stdin (input -): gltf, glb, obj, ply or off")
      ->check(CLI::IsMember({"gltf", "glb", "obj", "ply", "off"}));
}

io::Model load_input(const std::string& in, const std::string& format) {
  if (in != kStream) {
    if (!format.empty())
      throw mesh::InvalidInput("--input-format " + format + " is for a model read from stdin (-); " + in +
                               " is read by its extension");
    return io::load_model(in);
  }
  if (format.empty())
    throw mesh::InvalidInput(std::string(kStdinName) + ": a model read from stdin needs --input-format gltf|glb|obj|ply|off");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  if (std::cin.bad()) throw mesh::IoError(std::string(kStdinName) + ": cannot read stdin");
  io::LoadOptions options;
  options.side_files = false;
  return io::load_model_from_bytes(bytes, format, kStdinName, options);
}

void write_glb_to_stdout(const std::function<void(const fs::path& glb)>& write) {
  const PrivateFolder folder;
  const fs::path glb = folder.path() / "stdout.glb";
  write(glb);
  const io::ReadFileResult file = io::read_regular_file(glb);
  if (file.status != io::ReadFileStatus::kOk) throw mesh::IoError("stdout: " + file.message);
  std::cout.write(reinterpret_cast<const char*>(file.bytes.data()), static_cast<std::streamsize>(file.bytes.size()));
  std::cout.flush();
  if (!std::cout) throw mesh::IoError("stdout: cannot write the GLB (" + std::to_string(file.bytes.size()) + " bytes)");
}

}  // namespace cli
