#pragma once
// Models in and out of the command line, files or streams: "-" as an input reads stdin (its
// format given by --input-format, since a stream has no extension), "-" as an output writes
// GLB to stdout. Internal to the CLI.
#include <filesystem>
#include <functional>
#include <string>

#include "texture/io/load_model.h"

namespace CLI {
class App;
}

namespace cli {

// "-": the standard streams, and the name that stands for stdin in messages.
constexpr const char* kStream = "-";
constexpr const char* kStdinName = "<stdin>";

// --input-format gltf|glb|obj|ply|off, for an input of "-".
struct InputFlags {
  std::string format;
  void add(CLI::App* cmd);
};

// The model of `in`: a file, or (in == "-") all of stdin read into memory and parsed as
// `format`, the files it would name refused (io::LoadOptions::side_files). Throws
// mesh::InvalidInput (exit 2) for "-" without a format, a format with a file (whose
// extension decides), and an empty or broken stream, naming "<stdin>".
io::Model load_input(const std::string& in, const std::string& format);

// Runs `write` on a .glb in a private temporary folder, then copies that file to stdout and
// removes the folder: stdout gets the GLB only once it is complete (nothing when `write`
// throws). Throws mesh::IoError when stdout cannot take it.
void write_glb_to_stdout(const std::function<void(const std::filesystem::path& glb)>& write);

}  // namespace cli
