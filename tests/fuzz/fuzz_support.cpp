#include "tests/fuzz/fuzz_support.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "seams/mesh/errors.h"
#include "texture/io/load_model.h"

namespace fuzz {
namespace {

// This process's folder, removed at exit.
struct OwnFolder {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("texflat-fuzz-" + std::to_string(getpid()));
  OwnFolder() { std::filesystem::create_directories(path); }
  ~OwnFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

const std::filesystem::path& own_folder() {
  static const OwnFolder folder;
  return folder.path;
}

}  // namespace

int load_as_file(const uint8_t* data, size_t size, const char* extension) {
  const std::filesystem::path file = own_folder() / (std::string("input") + extension);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const io::Model model = io::load_model(file);
    (void)model;
  } catch (const mesh::InvalidInput&) {
  } catch (const mesh::IoError&) {  // a side file missing or unreadable: exit 2 as well
  }
  return 0;
}

}  // namespace fuzz
