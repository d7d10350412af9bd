#include "seams/mesh/repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "seams/mesh/errors.h"
#include "seams/mesh/disjoint_sets.h"
#include "seams/mesh/geometry.h"

namespace mesh {
namespace {


std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint64_t>(std::max(a, b));
}

// A pair of faces glued along an edge (a, b); faces on an edge with more than two faces
// are glued in pairs of opposite winding where possible, the rest left as boundary.
struct Link {
  int face0, face1;
  int a, b;
};

int local_edge(const Eigen::MatrixXi& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    const int u = F(f, k), v = F(f, (k + 1) % 3);
    if ((u == a && v == b) || (u == b && v == a)) return k;
  }
  return -1;
}

bool same_direction(const Eigen::MatrixXi& F, int f, int g, int a, int b) {
  return F(f, local_edge(F, f, a, b)) == F(g, local_edge(F, g, a, b));
}

std::vector<Link> glue_faces(const Eigen::MatrixXi& F, RepairReport& report, bool split_non_manifold) {
  std::vector<std::pair<std::uint64_t, int>> halfedges(3 * F.rows());
  for (int c = 0; c < 3 * F.rows(); ++c) halfedges[c] = {edge_key(F(c / 3, c % 3), F(c / 3, (c % 3 + 1) % 3)), c};
  std::sort(halfedges.begin(), halfedges.end());
  std::vector<Link> links;
  for (size_t i = 0; i < halfedges.size();) {
    size_t j = i;
    while (j < halfedges.size() && halfedges[j].first == halfedges[i].first) ++j;
    const int c0 = halfedges[i].second;
    const int a = F(c0 / 3, c0 % 3), b = F(c0 / 3, (c0 % 3 + 1) % 3);
    if (j - i == 2) {
      links.push_back({c0 / 3, halfedges[i + 1].second / 3, a, b});
    } else if (j - i > 2) {
      if (!split_non_manifold)
        throw InvalidInput("repair: edge (" + std::to_string(a) + ", " + std::to_string(b) + ") has " +
                           std::to_string(j - i) + " faces (non-manifold)");
      ++report.non_manifold_edges;
      // Pair each face with the first later face that runs the other way: a sheet continues
      // with opposite winding; unpaired faces keep the edge as their boundary.
      std::vector<bool> paired(j - i, false);
      for (size_t p = i; p < j; ++p) {
        if (paired[p - i]) continue;
        for (size_t q = p + 1; q < j; ++q) {
          const int f = halfedges[p].second / 3, g = halfedges[q].second / 3;
          if (!paired[q - i] && !same_direction(F, f, g, a, b)) {
            paired[p - i] = paired[q - i] = true;
            links.push_back({f, g, a, b});
            break;
          }
        }
      }
    }
    i = j;
  }
  return links;
}

// Gives every face an orientation agreeing with its glued neighbours (breadth first from the
// lowest face of each component); links that cannot agree (a Moebius strip) are cut. The
// orientation of the majority of faces is kept per component.
std::vector<bool> orient(Eigen::MatrixXi& F, std::vector<Link>& links, RepairReport& report, bool allowed) {
  const int nf = static_cast<int>(F.rows());
  std::vector<std::vector<int>> face_links(nf);
  for (int l = 0; l < static_cast<int>(links.size()); ++l) {
    face_links[links[l].face0].push_back(l);
    face_links[links[l].face1].push_back(l);
  }
  std::vector<int> flip(nf, -1);
  std::vector<bool> cut(links.size(), false);
  std::vector<int> queue;
  for (int seed = 0; seed < nf; ++seed) {
    if (flip[seed] >= 0) continue;
    queue.assign(1, seed);
    flip[seed] = 0;
    int flipped = 0;
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const int f = queue[qi];
      for (int l : face_links[f]) {
        const Link& link = links[l];
        const int g = link.face0 == f ? link.face1 : link.face0;
        const bool same = same_direction(F, f, g, link.a, link.b);
        const int wanted = flip[f] ^ (same ? 1 : 0);
        if (flip[g] < 0) {
          flip[g] = wanted;
          flipped += wanted;
          queue.push_back(g);
        } else if (flip[g] != wanted && !cut[l]) {
          cut[l] = true;
          ++report.non_orientable_cuts;
        }
      }
    }
    if (2 * flipped > static_cast<int>(queue.size()))
      for (int f : queue) flip[f] ^= 1;
  }
  std::vector<bool> flipped(nf, false);
  for (int f = 0; f < nf; ++f)
    if (flip[f] == 1) {
      if (!allowed) throw InvalidInput("repair: face " + std::to_string(f) + " is wound against its neighbours");
      std::swap(F(f, 1), F(f, 2));
      flipped[f] = true;
      ++report.flipped_faces;
    }
  std::vector<Link> kept;
  for (size_t l = 0; l < links.size(); ++l)
    if (!cut[l]) kept.push_back(links[l]);
  links = std::move(kept);
  return flipped;
}


struct FanSplit {
  Eigen::MatrixXi F;          // #F x 3 output vertex ids
  std::vector<int> to_input;  // output vertex -> input vertex
  std::vector<int> copies;    // per input vertex: output copies
  int used = 0;               // input vertices with at least one copy
};

// Corners at one vertex joined through glued edges form a fan; each fan is an output vertex.
// Vertices keep their order (minus unused ones); the extra copies of split vertices follow.
FanSplit split_fans(const Eigen::MatrixXi& F, const std::vector<Link>& links, int nv) {
  const int nf = static_cast<int>(F.rows());
  DisjointSets fans(3 * nf);
  for (const Link& link : links) {
    const int cf = 3 * link.face0 + local_edge(F, link.face0, link.a, link.b);
    const int cg = 3 * link.face1 + local_edge(F, link.face1, link.a, link.b);
    // Opposite halfedges: the start corner of one meets the end corner of the other.
    fans.unite(cf, next_corner(cg));
    fans.unite(next_corner(cf), cg);
  }
  FanSplit out;
  out.copies.assign(nv, 0);
  for (int c = 0; c < 3 * nf; ++c)
    if (fans.find(c) == c) ++out.copies[F(c / 3, c % 3)];
  std::vector<int> primary(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (out.copies[v] > 0) {
      primary[v] = static_cast<int>(out.to_input.size());
      out.to_input.push_back(v);
    }
  out.used = static_cast<int>(out.to_input.size());
  std::vector<int> new_vertex(3 * nf, -1);
  std::vector<bool> primary_taken(nv, false);
  out.F.resize(nf, 3);
  for (int c = 0; c < 3 * nf; ++c) {
    const int root = fans.find(c);
    if (new_vertex[root] < 0) {
      const int v = F(c / 3, c % 3);
      if (!primary_taken[v]) {
        primary_taken[v] = true;
        new_vertex[root] = primary[v];
      } else {
        new_vertex[root] = static_cast<int>(out.to_input.size());
        out.to_input.push_back(v);
      }
    }
    new_vertex[c] = new_vertex[root];
    out.F(c / 3, c % 3) = new_vertex[c];
  }
  return out;
}

// Faces beyond the first opposite pair on an edge, or wound like the face they share it with.
std::vector<int> faces_on_bad_edges(const Eigen::MatrixXi& F) {
  std::vector<std::pair<std::uint64_t, int>> halfedges(3 * F.rows());
  for (int c = 0; c < 3 * F.rows(); ++c) halfedges[c] = {edge_key(F(c / 3, c % 3), F(c / 3, (c % 3 + 1) % 3)), c};
  std::sort(halfedges.begin(), halfedges.end());
  std::vector<int> bad;
  for (size_t i = 0; i < halfedges.size();) {
    size_t j = i;
    while (j < halfedges.size() && halfedges[j].first == halfedges[i].first) ++j;
    if (j - i == 2 && F(halfedges[i].second / 3, halfedges[i].second % 3) ==
                          F(halfedges[i + 1].second / 3, halfedges[i + 1].second % 3))
      bad.push_back(halfedges[i + 1].second / 3);
    for (size_t h = i + 2; h < j; ++h) bad.push_back(halfedges[h].second / 3);
    i = j;
  }
  std::sort(bad.begin(), bad.end());
  bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  return bad;
}

void check_input(const TriMesh& welded) {
  const int nv = welded.num_vertices();
  for (int f = 0; f < welded.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = welded.F(f, k);
      if (v < 0 || v >= nv)
        throw InvalidInput("repair: face " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                           ", out of range (" + std::to_string(nv) + " vertices)");
      if (!welded.V.row(v).allFinite())
        throw InvalidInput("repair: vertex " + std::to_string(v) + " has non-finite coordinates");
    }
}

// The faces that are neither degenerate nor a repeat of an earlier face (as far as the
// options drop them), in input order.
std::vector<int> kept_faces(const TriMesh& welded, const RepairOptions& options, RepairReport& report) {
  std::vector<int> kept;
  for (int f = 0; f < welded.num_faces(); ++f) {
    const Eigen::Vector3i t = welded.F.row(f);
    const bool repeated = t(0) == t(1) || t(1) == t(2) || t(2) == t(0);
    if (options.drop_degenerate_faces &&
        (repeated || is_degenerate_triangle(welded.V.row(t(0)), welded.V.row(t(1)), welded.V.row(t(2))))) {
      ++report.degenerate_faces;
      continue;
    }
    if (repeated) throw InvalidInput("repair: face " + std::to_string(f) + " repeats a vertex");
    kept.push_back(f);
  }
  if (options.drop_duplicate_faces) {
    std::vector<std::pair<std::array<int, 3>, int>> keys;
    for (int f : kept) {
      std::array<int, 3> key{welded.F(f, 0), welded.F(f, 1), welded.F(f, 2)};
      std::sort(key.begin(), key.end());
      keys.push_back({key, f});
    }
    std::sort(keys.begin(), keys.end());
    std::vector<bool> duplicate(welded.num_faces(), false);
    for (size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first) duplicate[keys[i].second] = true;  // keeps the first face
    std::vector<int> unique;
    for (int f : kept)
      if (!duplicate[f]) unique.push_back(f);
    report.duplicate_faces = static_cast<int>(kept.size() - unique.size());
    kept = std::move(unique);
  }
  if (kept.empty())
    throw InvalidInput("repair: no non-degenerate faces (" + std::to_string(welded.num_faces()) + " faces, all of zero area)");
  return kept;
}

// One output vertex per fan. A fan can pass the same neighbour twice (two sheets that meet
// around both ends of an edge); the output then still has an edge with more than two
// faces, so the extra faces are detached from their neighbours and the fans recomputed.
FanSplit separate_fans(const Eigen::MatrixXi& F, std::vector<Link>& links, int nv, RepairReport& report) {
  const int nf = static_cast<int>(F.rows());
  FanSplit split = split_fans(F, links, nv);
  for (int pass = 0; pass < 8; ++pass) {
    const std::vector<int> detach = faces_on_bad_edges(split.F);
    if (detach.empty()) break;
    std::vector<bool> detached(nf, false);
    for (int f : detach) detached[f] = true;
    std::vector<Link> kept_links;
    for (const Link& link : links)
      if (!detached[link.face0] && !detached[link.face1]) kept_links.push_back(link);
    report.detached_faces += static_cast<int>(detach.size());
    links = std::move(kept_links);
    split = split_fans(F, links, nv);
  }
  if (!faces_on_bad_edges(split.F).empty()) throw InvalidInput("repair: could not separate the non-manifold edges");
  return split;
}

// The output mesh: the fans' vertices, the kept faces and their maps to the input.
void assemble(const TriMesh& welded, const std::vector<int>& kept, const FanSplit& split, RepairResult& result) {
  const int nf = static_cast<int>(kept.size());
  const std::vector<int>& to_input = split.to_input;
  result.mesh.V.resize(static_cast<Eigen::Index>(to_input.size()), 3);
  for (size_t i = 0; i < to_input.size(); ++i) result.mesh.V.row(i) = welded.V.row(to_input[i]);
  result.mesh.F.resize(nf, 3);
  result.mesh.F = split.F;
  result.to_input_face = Eigen::Map<const Eigen::VectorXi>(kept.data(), nf);
  result.to_input_vertex = Eigen::Map<const Eigen::VectorXi>(to_input.data(), static_cast<Eigen::Index>(to_input.size()));
  if (welded.face_primitive.size() == welded.F.rows()) {
    result.mesh.face_primitive.resize(nf);
    for (int i = 0; i < nf; ++i) result.mesh.face_primitive(i) = welded.face_primitive(kept[i]);
  }
}

}  // namespace

bool RepairReport::any() const {
  return degenerate_faces || duplicate_faces || non_manifold_edges || non_manifold_vertices || flipped_faces ||
         non_orientable_cuts || detached_faces;
}

std::vector<std::string> RepairReport::lines() const {
  std::vector<std::string> out;
  const auto add = [&](int n, const char* what) {
    if (n > 0) out.push_back(std::to_string(n) + " " + what);
  };
  add(degenerate_faces, "degenerate (zero-area) faces dropped");
  add(duplicate_faces, "duplicate faces dropped");
  add(non_manifold_edges, "non-manifold edges cut into manifold sheets");
  add(non_manifold_vertices, "non-manifold vertices split, one copy per fan");
  add(flipped_faces, "faces re-oriented to agree with their component");
  add(non_orientable_cuts, "edges cut because the surface is non-orientable");
  add(detached_faces, "faces detached where non-manifold sheets met on both ends of an edge");
  add(unreferenced_vertices, "unreferenced vertices left out");
  return out;
}

RepairResult repair(const TriMesh& welded, const RepairOptions& options) {
  const int nv = welded.num_vertices();
  check_input(welded);
  RepairReport report;
  const std::vector<int> kept = kept_faces(welded, options, report);
  const int nf = static_cast<int>(kept.size());
  Eigen::MatrixXi F(nf, 3);
  for (int i = 0; i < nf; ++i) F.row(i) = welded.F.row(kept[i]);
  std::vector<Link> links = glue_faces(F, report, options.split_non_manifold);
  RepairResult result;
  result.face_flipped = orient(F, links, report, options.orient_consistently);

  const FanSplit split = separate_fans(F, links, nv, report);
  for (int v = 0; v < nv; ++v)
    if (split.copies[v] > 1) ++report.non_manifold_vertices;
  if (!options.split_non_manifold && report.non_manifold_vertices > 0)
    throw InvalidInput("repair: " + std::to_string(report.non_manifold_vertices) + " non-manifold vertices");
  report.unreferenced_vertices = nv - split.used;
  assemble(welded, kept, split, result);
  result.report = report;
  return result;
}

}  // namespace mesh
