// The nesting depth of a JSON text, measured on the text itself: nlohmann parses without
// recursion, but tinygltf's conversion of the parsed value and texflat's own checks recurse,
// so a document nested thousands of levels deep would overflow the stack.
#include <string>
#include <vector>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

// One open container and the member or element of it being read.
struct Level {
  bool array = false;
  long long index = 0;  // arrays: the element being read
  std::string key;      // objects: the member being read
  bool expect_key = true;
};

// "/a/0/b/...": the JSON pointer of the too-deep value, its first components only.
std::string pointer_of(const std::vector<Level>& levels) {
  constexpr size_t kShown = 12;
  std::string out;
  for (size_t i = 0; i < levels.size() && i < kShown; ++i)
    out += "/" + (levels[i].array ? std::to_string(levels[i].index) : levels[i].key);
  if (levels.size() > kShown) out += "/...";
  return out.empty() ? "/" : out;
}

}  // namespace

void check_json_depth(const std::filesystem::path& file, const std::string& text, int max_depth) {
  std::vector<Level> levels;
  bool in_string = false, escaped = false, capture = false;
  std::string captured;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
        if (capture) levels.back().key = std::move(captured), captured.clear(), capture = false;
        continue;
      }
      if (capture) captured += c;
      continue;
    }
    switch (c) {
      case '"':
        in_string = true;
        capture = !levels.empty() && !levels.back().array && levels.back().expect_key;
        break;
      case ':':
        if (!levels.empty()) levels.back().expect_key = false;
        break;
      case ',':
        if (!levels.empty()) ++levels.back().index, levels.back().expect_key = true;
        break;
      case '{':
      case '[':
        if (static_cast<int>(levels.size()) >= max_depth)
          invalid(file, "JSON nested deeper than " + std::to_string(max_depth) + " levels at " + pointer_of(levels));
        levels.push_back(Level{c == '[', 0, {}, true});
        break;
      case '}':
      case ']':
        if (!levels.empty()) levels.pop_back();
        break;
      default: break;
    }
  }
}

}  // namespace io::detail
