// OFF reader: OFF, COFF, NOFF, CNOFF, STOFF (and combinations) headers, '#' comments,
// one record per line (a stray CR is whitespace). Counts are checked against the file size
// before anything is allocated.
#include <charconv>
#include <cmath>
#include <sstream>

#include "texture/io/readers.h"

namespace io::detail {
namespace {

namespace fs = std::filesystem;

struct Line {
  int number = 0;
  std::vector<std::string> tokens;
};

bool to_double(const std::string& t, double& v) {
  const char* b = t.data();
  if (*b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, t.data() + t.size(), v);
  return ec == std::errc() && ptr == t.data() + t.size();
}

bool to_int(const std::string& t, long long& v) {
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && ptr == t.data() + t.size();
}

// The file's records: the non-empty lines, '#' comments removed, split into tokens.
std::vector<Line> records_of(const std::string& text) {
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string raw;
  int n = 0;
  while (std::getline(in, raw)) {
    ++n;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    for (char& c : raw)
      if (c == '\r' || c == '\t' || c == '\f' || c == '\v') c = ' ';
    std::istringstream ls(raw);
    Line line{n, {}};
    std::string tok;
    while (ls >> tok) line.tokens.push_back(tok);
    if (!line.tokens.empty()) lines.push_back(std::move(line));
  }
  return lines;
}

// What the header keyword's prefix says the vertex records hold besides the position.
struct Variant {
  bool st = false, color = false, normal = false;
};

Variant variant_of(const fs::path& file, const Line& header) {
  const std::string& keyword = header.tokens[0];
  if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0)
    invalid(file, "line " + std::to_string(header.number) + ": expected an OFF header, got '" + keyword + "'");
  const std::string prefix = keyword.substr(0, keyword.size() - 3);
  Variant w;
  for (size_t i = 0; i < prefix.size(); ++i) {
    if (prefix.compare(i, 2, "ST") == 0) w.st = true, ++i;
    else if (prefix[i] == 'C') w.color = true;
    else if (prefix[i] == 'N') w.normal = true;
    else invalid(file, "line " + std::to_string(header.number) + ": unsupported OFF variant '" + keyword + "' (only 3D OFF)");
  }
  return w;
}

struct Counts {
  long long nv = 0, nf = 0;
};

// The counts follow the keyword on the same line or on the next one; `li` moves past them.
// They are checked against the file's size and its vertex records.
Counts read_counts(const fs::path& file, const std::vector<Line>& lines, size_t& li, unsigned long long size) {
  std::vector<std::string> count_tokens(lines[0].tokens.begin() + 1, lines[0].tokens.end());
  int count_line = lines[0].number;
  ++li;
  if (count_tokens.empty()) {
    if (li >= lines.size()) invalid(file, "missing vertex/face counts after the header");
    count_tokens = lines[li].tokens;
    count_line = lines[li].number;
    ++li;
  }
  if (count_tokens.size() < 2) invalid(file, "line " + std::to_string(count_line) + ": expected 'vertices faces [edges]'");
  Counts c;
  long long& nv = c.nv;
  long long& nf = c.nf;
  if (!to_int(count_tokens[0], nv) || !to_int(count_tokens[1], nf) || nv < 0 || nf < 0)
    invalid(file, "line " + std::to_string(count_line) + ": invalid counts '" + count_tokens[0] + " " + count_tokens[1] + "'");
  // Every vertex record is at least "0 0 0\n" (6 bytes), every face record at least "0\n".
  if (static_cast<unsigned long long>(nv) > size / 6 || static_cast<unsigned long long>(nf) > size / 2)
    invalid(file, "line " + std::to_string(count_line) + ": bogus counts (" + std::to_string(nv) + " vertices, " +
                      std::to_string(nf) + " faces) for a file of " + std::to_string(size) + " bytes");
  if (static_cast<long long>(lines.size() - li) < nv)
    invalid(file, "file ends after " + std::to_string(lines.size() - li) + " of " + std::to_string(nv) + " vertex records");
  return c;
}

// One vertex record into row v of g; returns whether a colour value exceeds 1 (bytes).
bool read_vertex(const fs::path& file, const Line& line, long long v, const Variant& w, PrimitiveGeometry& g) {
  const std::string at = "line " + std::to_string(line.number) + " (vertex " + std::to_string(v) + ")";
  const size_t need = 3 + (w.normal ? 3 : 0) + (w.color ? 3 : 0) + (w.st ? 2 : 0);
  if (line.tokens.size() < need)
    invalid(file, at + ": " + std::to_string(line.tokens.size()) + " values, expected " + std::to_string(need));
  std::vector<double> x(line.tokens.size());
  for (size_t k = 0; k < line.tokens.size(); ++k)
    if (!to_double(line.tokens[k], x[k])) invalid(file, at + ": invalid number '" + line.tokens[k] + "'");
  g.V.row(v) << x[0], x[1], x[2];
  size_t k = 3;
  if (w.normal) {
    g.N.row(v) << x[k], x[k + 1], x[k + 2];
    k += 3;
  }
  bool color_bytes = false;
  if (w.color) {
    const size_t nc = line.tokens.size() - k - (w.st ? 2 : 0) >= 4 ? 4 : 3;
    for (size_t c = 0; c < nc; ++c) {
      g.C(v, c) = x[k + c];
      color_bytes |= x[k + c] > 1.0;
    }
    k += nc;
  }
  if (w.st) g.UV[0].row(v) << x[k], 1.0 - x[k + 1];
  return color_bytes;
}

void read_vertices(const fs::path& file, const std::vector<Line>& lines, size_t& li, long long nv, const Variant& w,
                   PrimitiveGeometry& g) {
  g.V.resize(nv, 3);
  if (w.normal) g.N.resize(nv, 3);
  if (w.color) g.C = Eigen::MatrixXd::Ones(nv, 4);
  if (w.st) g.UV.assign(1, Eigen::MatrixXd::Zero(nv, 2));
  bool color_bytes = false;
  for (long long v = 0; v < nv; ++v, ++li) color_bytes |= read_vertex(file, lines[li], v, w, g);
  if (color_bytes) g.C /= 255.0;
  g.info.has_texcoord0 = w.st;
}

// The corners of face record f (its corner count first), each checked against nv.
std::vector<int> face_corners(const fs::path& file, const Line& line, long long f, long long nv) {
  const std::string at = "line " + std::to_string(line.number) + " (face record " + std::to_string(f) + ")";
  long long n = 0;
  if (!to_int(line.tokens[0], n) || n < 0) invalid(file, at + ": invalid corner count '" + line.tokens[0] + "'");
  if (static_cast<long long>(line.tokens.size()) - 1 < n)
    invalid(file, at + ": " + std::to_string(line.tokens.size() - 1) + " indices, but the record says " +
                      std::to_string(n) + " corners");
  std::vector<int> corners;
  for (long long k = 1; k <= n; ++k) {
    long long idx = 0;
    if (!to_int(line.tokens[k], idx)) invalid(file, at + ": invalid index '" + line.tokens[k] + "'");
    if (idx < 0 || idx >= nv)
      invalid(file, at + ": index " + std::to_string(idx) + " out of range (" + std::to_string(nv) + " vertices)");
    corners.push_back(static_cast<int>(idx));
  }
  return corners;
}

// The face records, triangulated; those with fewer than 3 corners are counted in `skipped`.
std::vector<std::array<int, 3>> read_faces(const fs::path& file, const std::vector<Line>& lines, size_t& li,
                                           const Counts& counts, const Eigen::MatrixXd& V, int& skipped) {
  std::vector<std::array<int, 3>> tris;
  for (long long f = 0; f < counts.nf; ++f, ++li) {
    if (li >= lines.size())
      invalid(file, "face record " + std::to_string(f) + ": file ends after " + std::to_string(f) + " of " +
                        std::to_string(counts.nf) + " face records");
    const std::vector<int> corners = face_corners(file, lines[li], f, counts.nv);
    if (corners.size() < 3) {
      ++skipped;
      continue;
    }
    for (const auto& t : triangulate_polygon(V, corners)) tris.push_back(t);
  }
  return tris;
}

}  // namespace

ReadResult read_off(const fs::path& file, const std::vector<unsigned char>& bytes) {
  const std::string text = decode_text(bytes);
  ReadResult read;
  const std::vector<Line> lines = records_of(text);
  if (lines.empty()) invalid(file, "empty file (no OFF header)");
  size_t li = 0;
  const Variant variant = variant_of(file, lines[0]);
  const Counts counts = read_counts(file, lines, li, text.size());
  const long long nv = counts.nv;

  PrimitiveGeometry g;
  g.info.mesh = 0;
  g.info.primitive = 0;
  g.where = "OFF mesh";
  read_vertices(file, lines, li, nv, variant, g);

  int skipped = 0;
  const std::vector<std::array<int, 3>> tris = read_faces(file, lines, li, counts, g.V, skipped);
  if (skipped) read.warnings.push_back(std::to_string(skipped) + " face records with fewer than 3 corners skipped");
  g.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) g.F(static_cast<Eigen::Index>(f), k) = tris[f][k];
  if (tris.empty())
    read.no_faces_reason = "point cloud: " + std::to_string(nv) + " vertices" +
                           (skipped ? ", " + std::to_string(skipped) + " face records with fewer than 3 corners" : "");
  read.primitives.push_back(std::move(g));
  return read;
}

}  // namespace io::detail
