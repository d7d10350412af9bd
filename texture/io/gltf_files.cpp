// The files of a written glTF: one .glb, or a .gltf and its .bin replaced as one unit.
//
// The pair: the new .bin never takes the name of a .bin the old .gltf at that path still
// uses, so until the .gltf is renamed into place (the one commit point) the old pair is intact,
// and after it the new pair is. The .bin is "<stem>.bin" unless that name is taken by the old
// .gltf or by the input; then "<stem>-1.bin", "<stem>-2.bin", ... The old pair's .bin, now
// unused, is removed after the commit when it has one of these names.
#include <unistd.h>

#include <cctype>
#include <set>

#include "seams/mesh/errors.h"
#include "texture/io/read_regular_file.h"
#include "texture/io/readers.h"
#include "texture/io/safe_output.h"

namespace io::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// RFC 3986 percent-encoding of a relative file name (glTF URIs).
std::string uri_encode(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string glb_bytes(const json& doc, const std::vector<unsigned char>& bin) {
  std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
  text.resize((text.size() + 3) / 4 * 4, ' ');
  std::string glb;
  auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = 12 + 8 + static_cast<uint32_t>(text.size()) + (bin.empty() ? 0 : 8 + static_cast<uint32_t>(bin.size()));
  glb.append("glTF", 4);
  u32(2);
  u32(total);
  u32(static_cast<uint32_t>(text.size()));
  u32(0x4E4F534Au);
  glb += text;
  if (!bin.empty()) {
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942u);
    glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  }
  return glb;
}

// The buffer URIs (plain file names only) of the .gltf now at `out`; unreadable: none.
std::set<std::string> buffers_used_by(const fs::path& out) {
  std::set<std::string> names;
  const ReadFileResult old = read_regular_file(out);
  if (old.status != ReadFileStatus::kOk) return names;
  const json doc = json::parse(old.bytes.begin(), old.bytes.end(), nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object() || !doc.contains("buffers") || !doc["buffers"].is_array()) return names;
  for (const json& b : doc["buffers"])
    if (b.is_object() && b.contains("uri") && b["uri"].is_string()) names.insert(b["uri"].get<std::string>());
  return names;
}

// The sidecar's name: see the top of the file. Without policy.replace an existing
// "<stem>.bin" is refused like an existing output.
fs::path choose_bin(const fs::path& out, const std::set<std::string>& old_uses, const OutputPolicy& policy) {
  const fs::path folder = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  for (int k = 0; k < 1000; ++k) {
    const std::string name = out.stem().string() + (k == 0 ? "" : "-" + std::to_string(k)) + ".bin";
    const fs::path candidate = folder / name;
    bool is_protected = false;
    for (const fs::path& p : policy.protected_) is_protected |= same_file(candidate, p);
    if (is_protected || old_uses.count(uri_encode(name))) continue;
    check_output(candidate, policy, "write_gltf");  // exists without --force: refused
    return candidate;
  }
  throw mesh::IoError("write_gltf: no free name for the buffer of " + out.string());
}

// The old pair's .bin when it has a name choose_bin gives and is not the new one.
void remove_old_bin(const fs::path& out, const std::set<std::string>& old_uses, const fs::path& new_bin,
                    const OutputPolicy& policy) {
  const std::string stem = out.stem().string();
  for (const std::string& uri : old_uses) {
    const bool ours = uri == uri_encode(stem + ".bin") ||
                      (uri.rfind(uri_encode(stem + "-"), 0) == 0 && uri.size() > 4 && uri.substr(uri.size() - 4) == ".bin" &&
                       uri.find('/') == std::string::npos && uri.find('%') == std::string::npos);
    const fs::path old = new_bin.parent_path() / uri;
    if (!ours || uri == uri_encode(new_bin.filename().string())) continue;
    bool is_protected = false;
    for (const fs::path& p : policy.protected_) is_protected |= same_file(old, p);
    if (!is_protected) ::unlink(old.c_str());
  }
}

}  // namespace

fs::path gltf_sidecar(const fs::path& out, const OutputPolicy& policy) {
  return choose_bin(out, policy.replace ? buffers_used_by(out) : std::set<std::string>{}, policy);
}

void publish_gltf(const fs::path& out, json& doc, const std::vector<unsigned char>& bin, const OutputPolicy& policy,
                  bool binary) {
  std::vector<fs::path> temps;
  try {
    if (binary) {
      temps.push_back(write_temporary(out, glb_bytes(doc, bin), "write_gltf"));
      publish_file(temps.back(), out, policy, "write_gltf");
      return;
    }
    const std::set<std::string> old_uses = policy.replace ? buffers_used_by(out) : std::set<std::string>{};
    fs::path bin_path;
    if (!bin.empty()) {
      bin_path = choose_bin(out, old_uses, policy);
      doc["buffers"][0]["uri"] = uri_encode(bin_path.filename().string());
      temps.push_back(write_temporary(bin_path, std::string(bin.begin(), bin.end()), "write_gltf"));
    }
    temps.push_back(write_temporary(out, doc.dump(2, ' ', false, json::error_handler_t::replace), "write_gltf"));
    if (!bin.empty()) publish_file(temps.front(), bin_path, policy, "write_gltf");
    try {
      publish_file(temps.back(), out, policy, "write_gltf");  // the commit
    } catch (...) {
      if (!bin.empty()) ::unlink(bin_path.c_str());  // ours, and nothing refers to it
      throw;
    }
    if (!bin.empty()) remove_old_bin(out, old_uses, bin_path, policy);
  } catch (...) {
    for (const fs::path& t : temps) ::unlink(t.c_str());
    throw;
  }
}

}  // namespace io::detail
