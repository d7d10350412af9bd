// PLY reader: ascii, binary_little_endian, binary_big_endian; vertex positions, normals,
// colours and uv; faces as index lists (n-gons triangulated). Element counts are checked
// against the bytes left in the file before anything is allocated.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

namespace fs = std::filesystem;

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Invalid };

Scalar scalar_of(const std::string& s) {
  if (s == "char" || s == "int8") return Scalar::Int8;
  if (s == "uchar" || s == "uint8") return Scalar::UInt8;
  if (s == "short" || s == "int16") return Scalar::Int16;
  if (s == "ushort" || s == "uint16") return Scalar::UInt16;
  if (s == "int" || s == "int32") return Scalar::Int32;
  if (s == "uint" || s == "uint32") return Scalar::UInt32;
  if (s == "float" || s == "float32") return Scalar::Float32;
  if (s == "double" || s == "float64") return Scalar::Float64;
  return Scalar::Invalid;
}

int scalar_size(Scalar s) {
  switch (s) {
    case Scalar::Int8:
    case Scalar::UInt8: return 1;
    case Scalar::Int16:
    case Scalar::UInt16: return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
    case Scalar::Invalid: return 0;
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::Float32;
  bool list = false;
  Scalar count_type = Scalar::UInt8;
};
struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

enum class Format { Ascii, BinaryLittle, BinaryBig };

class Cursor {
 public:
  Cursor(const fs::path& file, const std::vector<unsigned char>& bytes, size_t pos, Format format)
      : file_(file), bytes_(bytes), pos_(pos), format_(format) {}

  size_t remaining() const { return bytes_.size() - pos_; }

  double read(Scalar type, const std::string& where) {
    if (format_ == Format::Ascii) {
      skip_space();
      const size_t start = pos_;
      while (pos_ < bytes_.size() && !std::isspace(bytes_[pos_])) ++pos_;
      if (start == pos_) invalid(file_, where + ": unexpected end of file");
      std::string tok(bytes_.begin() + start, bytes_.begin() + pos_);
      const char* b = tok.data();
      if (*b == '+') ++b;
      double v = 0;
      const auto [ptr, ec] = std::from_chars(b, tok.data() + tok.size(), v);
      if (ec != std::errc() || ptr != tok.data() + tok.size()) invalid(file_, where + ": invalid number '" + tok + "'");
      return v;
    }
    const int n = scalar_size(type);
    if (remaining() < static_cast<size_t>(n)) invalid(file_, where + ": unexpected end of file");
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, n);
    pos_ += n;
    if ((format_ == Format::BinaryBig) != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
    switch (type) {
      case Scalar::Int8: { int8_t v; std::memcpy(&v, b, 1); return v; }
      case Scalar::UInt8: return b[0];
      case Scalar::Int16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::UInt16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::Int32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::UInt32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::Float32: { float v; std::memcpy(&v, b, 4); return v; }
      case Scalar::Float64: { double v; std::memcpy(&v, b, 8); return v; }
      case Scalar::Invalid: break;
    }
    return 0;
  }

 private:
  void skip_space() {
    while (pos_ < bytes_.size() && std::isspace(bytes_[pos_])) ++pos_;
  }
  const fs::path& file_;
  const std::vector<unsigned char>& bytes_;
  size_t pos_;
  Format format_;
};

double color_scale(Scalar t) {
  switch (t) {
    case Scalar::UInt8: return 1.0 / 255.0;
    case Scalar::UInt16: return 1.0 / 65535.0;
    default: return 1.0;
  }
}

// The text of the header line at `pos`, trailing whitespace removed; `pos` moves past it.
std::string next_line(const std::vector<unsigned char>& bytes, size_t& pos) {
  const size_t start = pos;
  while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
  std::string line(bytes.begin() + start, bytes.begin() + pos);
  if (pos < bytes.size()) ++pos;
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  return line;
}

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  size_t body = 0;  // where the elements' data begin
};

Format format_of(const fs::path& file, std::istringstream& ls, const std::string& at) {
  std::string f;
  ls >> f;
  if (f == "ascii") return Format::Ascii;
  if (f == "binary_little_endian") return Format::BinaryLittle;
  if (f == "binary_big_endian") return Format::BinaryBig;
  invalid(file, at + ": unknown format '" + f + "'");
}

Element element_of(const fs::path& file, std::istringstream& ls, const std::string& at) {
  Element e;
  std::string count;
  ls >> e.name >> count;
  const auto [ptr, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
  if (ec != std::errc() || ptr != count.data() + count.size() || e.count < 0)
    invalid(file, at + ": invalid element count '" + count + "'");
  return e;
}

Property property_of(const fs::path& file, std::istringstream& ls, const std::string& at) {
  Property p;
  std::string t;
  ls >> t;
  if (t == "list") {
    std::string ct, it;
    ls >> ct >> it >> p.name;
    p.list = true;
    p.count_type = scalar_of(ct);
    p.type = scalar_of(it);
    if (p.count_type == Scalar::Invalid || p.type == Scalar::Invalid || p.count_type == Scalar::Float32 ||
        p.count_type == Scalar::Float64)
      invalid(file, at + ": invalid list types '" + ct + " " + it + "'");
  } else {
    ls >> p.name;
    p.type = scalar_of(t);
    if (p.type == Scalar::Invalid) invalid(file, at + ": unknown property type '" + t + "'");
  }
  return p;
}

// Header: lines up to "end_header".
Header read_header(const fs::path& file, const std::vector<unsigned char>& bytes, std::vector<std::string>& warnings) {
  Header h;
  size_t& pos = h.body;
  if (next_line(bytes, pos) != "ply") invalid(file, "line 1: not a PLY file (expected 'ply')");
  bool have_format = false, ended = false;
  for (int line_no = 2; pos < bytes.size(); ++line_no) {
    const std::string line = next_line(bytes, pos);
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    const std::string at = "header line " + std::to_string(line_no);
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      h.format = format_of(file, ls, at);
      have_format = true;
    } else if (key == "element") {
      h.elements.push_back(element_of(file, ls, at));
    } else if (key == "property") {
      if (h.elements.empty()) invalid(file, at + ": property before any element");
      h.elements.back().properties.push_back(property_of(file, ls, at));
    } else {
      warnings.push_back(at + ": unknown header line '" + line + "' ignored");
    }
  }
  if (!ended) invalid(file, "header has no end_header line");
  if (!have_format) invalid(file, "header has no format line");
  return h;
}

// What the elements hold: the vertices' attributes and the faces' and strips' index lists.
struct Body {
  std::vector<Eigen::Vector3d> V, N;
  std::vector<Eigen::Vector4d> C;
  std::vector<Eigen::Vector2d> UV;
  std::vector<std::vector<long long>> polygons, strips;  // strips: -1 restarts a strip
  bool has_n = false, has_c = false, has_uv = false;
  long long num_vertices = -1;
};

// Refuse counts the rest of the file cannot hold, before allocating anything.
void check_element_fits(const fs::path& file, const Element& e, const Cursor& cur, Format format) {
  size_t min_bytes = 0;
  for (const Property& p : e.properties)
    min_bytes += format == Format::Ascii ? 2 : static_cast<size_t>(scalar_size(p.list ? p.count_type : p.type));
  // Entries without properties take no bytes: their count alone could ask for any time and memory.
  if (min_bytes == 0 && e.count > 0)
    invalid(file, "element '" + e.name + "' claims " + std::to_string(e.count) + " entries but has no properties");
  if (min_bytes > 0 && static_cast<unsigned long long>(e.count) > cur.remaining() / min_bytes)
    invalid(file, "element '" + e.name + "' claims " + std::to_string(e.count) + " entries, but only " +
                      std::to_string(cur.remaining()) + " bytes follow the header");
}

void begin_vertices(const fs::path& file, const Element& e, Body& b) {
  if (b.num_vertices >= 0) invalid(file, "more than one vertex element");
  b.num_vertices = e.count;
  for (const Property& p : e.properties) {
    b.has_n |= p.name == "nx";
    b.has_c |= p.name == "red" || p.name == "diffuse_red" || p.name == "r";
    b.has_uv |= p.name == "s" || p.name == "u" || p.name == "texture_u" || p.name == "texture_s";
  }
  b.V.reserve(e.count);
}

std::vector<long long> read_list(const fs::path& file, Cursor& cur, Format format, const Property& p,
                                 const std::string& where) {
  const double count = cur.read(p.count_type, where);
  if (count < 0 || count != std::floor(count) ||
      count * (format == Format::Ascii ? 1 : scalar_size(p.type)) > cur.remaining())
    invalid(file, where + ": invalid list length " + std::to_string(count) + " of '" + p.name + "'");
  std::vector<long long> list(static_cast<size_t>(count));
  for (auto& v : list) {
    const double d = cur.read(p.type, where);
    v = std::isfinite(d) && std::abs(d) < 9e18 ? static_cast<long long>(d) : -1;
    if (d != std::floor(d)) v = -1;
  }
  return list;
}

struct VertexValues {
  Eigen::Vector3d x{0, 0, 0}, n{0, 0, 0};
  Eigen::Vector4d c{1, 1, 1, 1};
  Eigen::Vector2d uv{0, 0};
};

void set_vertex_property(const Property& p, double v, VertexValues& w) {
  const std::string& k = p.name;
  if (k == "x") w.x[0] = v;
  else if (k == "y") w.x[1] = v;
  else if (k == "z") w.x[2] = v;
  else if (k == "nx") w.n[0] = v;
  else if (k == "ny") w.n[1] = v;
  else if (k == "nz") w.n[2] = v;
  else if (k == "red" || k == "diffuse_red" || k == "r") w.c[0] = v * color_scale(p.type);
  else if (k == "green" || k == "diffuse_green" || k == "g") w.c[1] = v * color_scale(p.type);
  else if (k == "blue" || k == "diffuse_blue" || k == "b") w.c[2] = v * color_scale(p.type);
  else if (k == "alpha" || k == "a") w.c[3] = v * color_scale(p.type);
  else if (k == "s" || k == "u" || k == "texture_u" || k == "texture_s") w.uv[0] = v;
  else if (k == "t" || k == "v" || k == "texture_v" || k == "texture_t") w.uv[1] = 1.0 - v;  // PLY v up
}

void push_vertex(const VertexValues& w, Body& b) {
  b.V.push_back(w.x);
  if (b.has_n) b.N.push_back(w.n);
  if (b.has_c) b.C.push_back(w.c);
  if (b.has_uv) b.UV.push_back(w.uv);
}

// One entry of element `e`: its properties in order, kept where they belong.
void read_entry(const fs::path& file, Cursor& cur, Format format, const Element& e, long long i, Body& b) {
  const bool is_vertex = e.name == "vertex";
  const bool is_face = e.name == "face";
  const std::string where = "element '" + e.name + "' " + std::to_string(i);
  VertexValues w;
  for (const Property& p : e.properties) {
    if (p.list) {
      std::vector<long long> list = read_list(file, cur, format, p, where);
      if (is_face && (p.name == "vertex_indices" || p.name == "vertex_index")) b.polygons.push_back(std::move(list));
      if (e.name == "tristrips" && p.name == "vertex_indices") b.strips.push_back(std::move(list));
      continue;
    }
    const double v = cur.read(p.type, where);
    if (!is_vertex) continue;
    set_vertex_property(p, v, w);
  }
  if (is_vertex) push_vertex(w, b);
}

Body read_body(const fs::path& file, const std::vector<unsigned char>& bytes, const Header& h) {
  Cursor cur(file, bytes, h.body, h.format);
  Body b;
  for (const Element& e : h.elements) {
    check_element_fits(file, e, cur, h.format);
    if (e.name == "vertex") begin_vertices(file, e, b);
    for (long long i = 0; i < e.count; ++i) read_entry(file, cur, h.format, e, i, b);
  }
  if (b.num_vertices < 0) invalid(file, "no vertex element");
  return b;
}

void set_vertices(const Body& b, PrimitiveGeometry& g) {
  const int nv = static_cast<int>(b.V.size());
  g.V.resize(nv, 3);
  for (int i = 0; i < nv; ++i) g.V.row(i) = b.V[i].transpose();
  if (b.has_n) {
    g.N.resize(nv, 3);
    for (int i = 0; i < nv; ++i) g.N.row(i) = b.N[i].transpose();
  }
  if (b.has_c) {
    g.C.resize(nv, 4);
    for (int i = 0; i < nv; ++i) g.C.row(i) = b.C[i].transpose();
  }
  if (b.has_uv) {
    g.UV.assign(1, Eigen::MatrixXd(nv, 2));
    for (int i = 0; i < nv; ++i) g.UV[0].row(i) = b.UV[i].transpose();
  }
}

void triangulate_faces(const fs::path& file, const Body& b, const Eigen::MatrixXd& V, int nv,
                       std::vector<std::array<int, 3>>& tris, int& skipped) {
  const auto& polygons = b.polygons;
  for (size_t f = 0; f < polygons.size(); ++f) {
    for (long long v : polygons[f])
      if (v < 0 || v >= nv)
        invalid(file, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " out of range (" +
                          std::to_string(nv) + " vertices)");
    if (polygons[f].size() < 3) {
      ++skipped;
      continue;
    }
    std::vector<int> corners(polygons[f].begin(), polygons[f].end());
    for (const auto& t : triangulate_polygon(V, corners)) tris.push_back(t);
  }
}

void triangulate_strips(const fs::path& file, const Body& b, int nv, std::vector<std::array<int, 3>>& tris) {
  const auto& strips = b.strips;
  for (size_t s = 0; s < strips.size(); ++s) {
    size_t start = 0;
    for (size_t i = 0; i <= strips[s].size(); ++i) {
      if (i < strips[s].size() && strips[s][i] != -1) continue;
      for (size_t k = start; k + 2 < i; ++k) {
        const long long a = strips[s][k], b = strips[s][k + 1], c = strips[s][k + 2];
        for (long long v : {a, b, c})
          if (v < 0 || v >= nv)
            invalid(file, "tristrips " + std::to_string(s) + ": vertex index " + std::to_string(v) + " out of range (" +
                              std::to_string(nv) + " vertices)");
        if ((k - start) % 2 == 0) tris.push_back({int(a), int(b), int(c)});
        else tris.push_back({int(b), int(a), int(c)});
      }
      start = i + 1;
    }
  }
}

void set_faces(const std::vector<std::array<int, 3>>& tris, PrimitiveGeometry& g) {
  g.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) g.F(static_cast<Eigen::Index>(f), k) = tris[f][k];
}

}  // namespace

ReadResult read_ply(const fs::path& file, const std::vector<unsigned char>& bytes) {
  ReadResult read;
  const Header header = read_header(file, bytes, read.warnings);
  const Body body = read_body(file, bytes, header);

  PrimitiveGeometry g;
  g.info.mesh = 0;
  g.info.primitive = 0;
  g.where = "vertex/face elements";
  const int nv = static_cast<int>(body.V.size());
  set_vertices(body, g);
  std::vector<std::array<int, 3>> tris;
  int skipped = 0;
  triangulate_faces(file, body, g.V, nv, tris, skipped);
  triangulate_strips(file, body, nv, tris);
  if (skipped) read.warnings.push_back(std::to_string(skipped) + " faces with fewer than 3 corners skipped");
  set_faces(tris, g);
  if (tris.empty()) read.no_faces_reason = "point cloud: " + std::to_string(nv) + " vertices";
  else g.info.has_texcoord0 = body.has_uv;
  read.primitives.push_back(std::move(g));
  return read;
}

}  // namespace io::detail
