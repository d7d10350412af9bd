// OBJ reader. The geometry records are parsed here, strictly, because tinyobjloader 2.0rc10
// (Debian) reads invalid numbers such as "3.1+e2" and "inf"/"nan" silently as numbers or 0,
// does not name lines in its errors and cannot read UTF-16. tinyobjloader parses the .mtl.
#include <tiny_obj_loader.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "texture/io/read_regular_file.h"
#include "texture/io/readers.h"

namespace io::detail {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      if (!cur.empty()) out.push_back(std::move(cur)), cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

bool parse_double(const std::string& token, double& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return false;
  }
  if (b == e) return false;
  const auto [ptr, ec] = std::from_chars(b, e, out);
  if (ec == std::errc::result_out_of_range) {  // overflow: +-inf like strtod; underflow: 0
    out = std::strtod(std::string(b, e).c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == e;
}

bool parse_int(const std::string& token, long long& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && ptr == e && b != e;
}

std::string rest_of(const std::string& line, const std::string& keyword) {
  size_t at = line.find(keyword);
  at = at == std::string::npos ? 0 : at + keyword.size();
  std::string s = line.substr(at);
  const size_t b = s.find_first_not_of(" \t\r");
  const size_t e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

struct Corner {
  long long v = -1, t = -1, n = -1;  // 0-based, -1 absent
};
struct FaceRecord {
  std::vector<Corner> corners;
  int primitive = 0;
  int line = 0;
};

// The records of one OBJ file, parsed line by line: positions (with optional colours),
// texture coordinates, normals, faces per (group, material) primitive, the .mtl materials.
class ObjParser {
 public:
  ObjParser(const fs::path& file, ReadResult& read, bool side_files)
      : file_(file), read_(read), side_files_(side_files) {}

  void parse(const std::string& text) {
    size_t pos = 0;
    std::string line;
    int line_no = 0;
    while (next_line(text, pos, line)) {
      ++line_no;
      join_continuations(text, pos, line, line_no);
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      const std::vector<std::string> tok = split_ws(line);
      if (!tok.empty()) record(line, tok, line_no);
    }
  }

  std::vector<Eigen::Vector3d> positions, normals;
  std::vector<Eigen::Vector2d> texcoords;
  std::vector<Eigen::Vector4d> colors;
  bool any_color = false;
  std::vector<FaceRecord> faces;
  std::vector<std::pair<std::string, std::string>> primitive_keys;  // (group, material)
  std::vector<tinyobj::material_t> mtl;
  std::map<std::string, int> mtl_index;
  int lines = 0, points = 0, empty_faces = 0, short_faces = 0;

 private:
  // Lines straight from `text` (an istringstream would hold a second copy of the file).
  static bool next_line(const std::string& text, size_t& pos, std::string& out) {
    if (pos >= text.size()) return false;
    const size_t end = std::min(text.find('\n', pos), text.size());
    out.assign(text, pos, end - pos);
    pos = end + 1;
    return true;
  }

  static void join_continuations(const std::string& text, size_t& pos, std::string& line, int& line_no) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    while (!line.empty() && line.back() == '\\') {  // line continuation
      line.pop_back();
      std::string more;
      if (!next_line(text, pos, more)) break;
      ++line_no;
      line += " " + more;
      while (!line.empty() && line.back() == '\r') line.pop_back();
    }
  }

  void record(const std::string& line, const std::vector<std::string>& tok, int line_no) {
    const std::string& key = tok[0];
    const std::string at = "line " + std::to_string(line_no);
    if (key == "v") {
      const std::vector<double> v = numbers(tok, at, 3, 7);
      positions.emplace_back(v[0], v[1], v[2]);
      if (v.size() >= 6) {
        const size_t c = v.size() == 7 ? 4 : 3;
        colors.emplace_back(v[c], v[c + 1], v[c + 2], 1.0);
        any_color = true;
      } else {
        colors.emplace_back(1.0, 1.0, 1.0, 1.0);
      }
    } else if (key == "vt") {
      const std::vector<double> v = numbers(tok, at, 1, 3);
      texcoords.emplace_back(v[0], v.size() > 1 ? 1.0 - v[1] : 1.0);  // OBJ v up -> glTF v down
    } else if (key == "vn") {
      const std::vector<double> v = numbers(tok, at, 3, 3);
      normals.emplace_back(v[0], v[1], v[2]);
    } else if (key == "f") {
      face(tok, at, line_no);
    } else if (key == "l") {
      ++lines;
    } else if (key == "p") {
      ++points;
    } else if (key == "g" || key == "o") {
      group_ = rest_of(line, key);
    } else if (key == "usemtl") {
      material_ = rest_of(line, key);
    } else if (key == "mtllib") {
      if (!side_files_)
        invalid(file_, at + ": mtllib '" + rest_of(line, key) + "' names a file beside the model, which a stream "
                       "does not have (send the model as .glb, or without mtllib)");
      if (!load_mtllib(rest_of(line, key), line_no))
        for (size_t i = 1; i < tok.size(); ++i)
          if (!load_mtllib(tok[i], line_no)) read_.warnings.push_back(at + ": mtllib '" + tok[i] + "' not found");
    }
  }

  std::vector<double> numbers(const std::vector<std::string>& tok, const std::string& at, size_t min_count,
                              size_t max_count) const {
    const std::string& key = tok[0];
    if (tok.size() - 1 < min_count || tok.size() - 1 > max_count)
      invalid(file_, at + ": '" + key + "' record with " + std::to_string(tok.size() - 1) + " values, expected " +
                         std::to_string(min_count) + (max_count > min_count ? ".." + std::to_string(max_count) : ""));
    std::vector<double> v(tok.size() - 1);
    for (size_t i = 1; i < tok.size(); ++i)
      if (!parse_double(tok[i], v[i - 1])) invalid(file_, at + ": invalid number '" + tok[i] + "' in '" + key + "' record");
    return v;
  }

  void face(const std::vector<std::string>& tok, const std::string& at, int line_no) {
    if (tok.size() == 1) {
      ++empty_faces;
      read_.warnings.push_back(at + ": empty face record skipped");
      return;
    }
    FaceRecord f;
    f.line = line_no;
    for (size_t i = 1; i < tok.size(); ++i) f.corners.push_back(corner(tok[i], at));
    if (f.corners.size() < 3) {
      ++short_faces;
      read_.warnings.push_back(at + ": face record with " + std::to_string(f.corners.size()) + " corners skipped");
      return;
    }
    f.primitive = current_primitive();
    faces.push_back(std::move(f));
  }

  // One v[/vt[/vn]] corner; negative indices count back from the records so far.
  Corner corner(const std::string& token, const std::string& at) const {
    Corner c;
    long long* slot[3] = {&c.v, &c.t, &c.n};
    const long long counts[3] = {static_cast<long long>(positions.size()), static_cast<long long>(texcoords.size()),
                                 static_cast<long long>(normals.size())};
    const char* what[3] = {"vertex", "texture coordinate", "normal"};
    size_t start = 0;
    for (int part = 0; part < 3; ++part) {
      const size_t slash = token.find('/', start);
      const std::string s = token.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
      if (!s.empty() || part == 0) {
        long long idx = 0;
        if (!parse_int(s, idx)) invalid(file_, at + ": invalid index '" + token + "' in face record");
        if (idx == 0) invalid(file_, at + ": " + what[part] + " index 0 in '" + token + "' (OBJ indices start at 1)");
        if (idx < 0) {
          if (-idx > counts[part])
            invalid(file_, at + ": " + what[part] + " index " + std::to_string(idx) + " out of range (" +
                               std::to_string(counts[part]) + " defined before this line)");
          *slot[part] = counts[part] + idx;
        } else {
          *slot[part] = idx - 1;
        }
      }
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
    return c;
  }

  int current_primitive() {
    const auto key = std::make_pair(group_, material_);
    auto it = primitive_of_.find(key);
    if (it != primitive_of_.end()) return it->second;
    const int id = static_cast<int>(primitive_keys.size());
    primitive_of_.emplace(key, id);
    primitive_keys.push_back(key);
    return id;
  }

  // False when the file is not there (the caller then tries the name's words one by one).
  bool load_mtllib(const std::string& name, int line_no) {
    const fs::path folder = fs::absolute(file_).parent_path();
    const fs::path rel(name);
    bool outside = rel.is_absolute() || name.find(':') != std::string::npos;
    for (const auto& part : rel)
      if (part == "..") outside = true;
    if (outside) {
      read_.warnings.push_back("line " + std::to_string(line_no) + ": mtllib '" + name +
                               "' is outside the model's folder, not read");
      return true;
    }
    const ReadFileResult bytes = read_regular_file(folder / rel);
    if (bytes.status == ReadFileStatus::kNotFound) return false;
    if (bytes.status != ReadFileStatus::kOk) {
      read_.warnings.push_back("line " + std::to_string(line_no) + ": mtllib '" + name + "' " + bytes.message +
                               ": not read");
      return true;
    }
    read_.side_files.push_back(folder / rel);
    std::istringstream in(decode_text(bytes.bytes));
    std::string warn, err;
    tinyobj::LoadMtl(&mtl_index, &mtl, &in, &warn, &err);
    if (!err.empty()) read_.warnings.push_back("mtllib '" + name + "': " + err);
    return true;
  }

  const fs::path& file_;
  ReadResult& read_;
  const bool side_files_;
  std::string group_, material_;
  std::map<std::pair<std::string, std::string>, int> primitive_of_;
};

// Indices against the final counts (OBJ allows forward references).
void check_indices(const fs::path& file, const ObjParser& obj) {
  const long long counts[3] = {static_cast<long long>(obj.positions.size()), static_cast<long long>(obj.texcoords.size()),
                               static_cast<long long>(obj.normals.size())};
  for (const FaceRecord& f : obj.faces)
    for (const Corner& c : f.corners) {
      const long long idx[3] = {c.v, c.t, c.n};
      const char* what[3] = {"vertex", "texture coordinate", "normal"};
      for (int part = 0; part < 3; ++part)
        if (idx[part] >= counts[part])
          invalid(file, "line " + std::to_string(f.line) + ": " + what[part] + " index " + std::to_string(idx[part] + 1) +
                            " out of range (" + std::to_string(counts[part]) + " defined)");
    }
}

// Materials used, in order of first use; names no mtllib defines fall back to the default.
// Returns each primitive's material (-1: the default).
std::vector<int> used_materials(const ObjParser& obj, ReadResult& read) {
  std::map<std::string, int> material_id;
  std::vector<int> prim_material(obj.primitive_keys.size(), -1);
  for (size_t p = 0; p < obj.primitive_keys.size(); ++p) {
    const std::string& name = obj.primitive_keys[p].second;
    if (name.empty()) continue;
    auto it = obj.mtl_index.find(name);
    if (it == obj.mtl_index.end()) {
      read.warnings.push_back("material '" + name + "' is not defined by any mtllib: default material used");
      continue;
    }
    auto [mit, inserted] = material_id.emplace(name, static_cast<int>(read.materials.size()));
    if (inserted) {
      read.materials.push_back(name);
      const tinyobj::material_t& m = obj.mtl[it->second];
      read.material_colors.emplace_back(m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve);
    }
    prim_material[p] = mit->second;
  }
  return prim_material;
}

// Primitive p's vertices (one per distinct v/vt/vn) and its faces, polygons triangulated.
PrimitiveGeometry primitive(const ObjParser& obj, size_t p, int material) {
  PrimitiveGeometry g;
  g.info.mesh = 0;
  g.info.primitive = static_cast<int>(p);
  g.info.name = obj.primitive_keys[p].first;
  g.info.material = material;
  g.where = "primitive " + std::to_string(p) + (g.info.name.empty() ? "" : " (group '" + g.info.name + "')");
  std::map<std::array<long long, 3>, int> local;
  std::vector<Corner> verts;
  std::vector<std::array<int, 3>> tris;
  bool has_t = false, has_n = false;
  for (const FaceRecord& f : obj.faces) {
    if (f.primitive != static_cast<int>(p)) continue;
    std::vector<int> corners;
    for (const Corner& c : f.corners) {
      auto [it, inserted] = local.emplace(std::array<long long, 3>{c.v, c.t, c.n}, static_cast<int>(verts.size()));
      if (inserted) verts.push_back(c);
      has_t |= c.t >= 0;
      has_n |= c.n >= 0 && !obj.normals.empty();
      corners.push_back(it->second);
    }
    Eigen::MatrixXd P(corners.size(), 3);
    std::vector<int> ids(corners.size());
    for (size_t k = 0; k < corners.size(); ++k) {
      P.row(k) = obj.positions[verts[corners[k]].v].transpose();
      ids[k] = static_cast<int>(k);
    }
    for (const auto& t : triangulate_polygon(P, ids)) tris.push_back({corners[t[0]], corners[t[1]], corners[t[2]]});
  }
  const int nv = static_cast<int>(verts.size());
  g.V.resize(nv, 3);
  if (has_n) g.N = Eigen::MatrixXd::Zero(nv, 3);
  if (has_t) g.UV.assign(1, Eigen::MatrixXd::Zero(nv, 2));
  if (obj.any_color) g.C.resize(nv, 4);
  g.file_vertex.resize(nv);
  for (int i = 0; i < nv; ++i) {
    const Corner& c = verts[i];
    g.V.row(i) = obj.positions[c.v].transpose();
    g.file_vertex[i] = static_cast<int>(c.v);
    if (has_n && c.n >= 0) g.N.row(i) = obj.normals[c.n].transpose();
    if (has_t && c.t >= 0) g.UV[0].row(i) = obj.texcoords[c.t].transpose();
    if (obj.any_color) g.C.row(i) = obj.colors[c.v].transpose();
  }
  g.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) g.F(static_cast<Eigen::Index>(f), k) = tris[f][k];
  return g;
}

// Why a file without faces has none.
std::string no_faces_reason(const ObjParser& obj) {
  std::string reason;
  if (obj.lines > 0 && obj.points == 0) reason = "lines only: " + std::to_string(obj.lines) + " 'l' elements";
  else if (obj.points > 0 && obj.lines == 0) reason = "points only: " + std::to_string(obj.points) + " 'p' elements";
  else if (obj.points > 0 && obj.lines > 0) reason = "points and lines only";
  else if (!obj.positions.empty()) reason = "point cloud: " + std::to_string(obj.positions.size()) + " vertices";
  else reason = "no vertices either";
  if (obj.empty_faces + obj.short_faces > 0)
    reason += ", " + std::to_string(obj.empty_faces + obj.short_faces) + " malformed face records skipped";
  return reason;
}

}  // namespace

ReadResult read_obj(const fs::path& file, const std::vector<unsigned char>& bytes, const LoadOptions& options) {
  ReadResult read;
  ObjParser obj(file, read, options.side_files);
  obj.parse(decode_text(bytes));
  check_indices(file, obj);
  if (obj.lines + obj.points > 0 && !obj.faces.empty())
    read.warnings.push_back(std::to_string(obj.lines) + " line and " + std::to_string(obj.points) +
                            " point elements skipped");
  const std::vector<int> prim_material = used_materials(obj, read);
  for (size_t p = 0; p < obj.primitive_keys.size(); ++p) read.primitives.push_back(primitive(obj, p, prim_material[p]));
  if (obj.faces.empty()) read.no_faces_reason = no_faces_reason(obj);
  return read;
}

}  // namespace io::detail
