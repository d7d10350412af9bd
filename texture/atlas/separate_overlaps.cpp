#include "texture/atlas/separate_overlaps.h"

#include <algorithm>
#include <deque>


#include "texture/atlas/chart_sweep.h"
#include "seams/mesh/disjoint_sets.h"

namespace atlas {
namespace {

using LocalPairs = std::vector<std::pair<int, int>>;  // local faces of one SweepChart

// The overlapping faces grouped into regions: faces in a pair, joined through shared edges.
struct Regions {
  std::vector<int> of;                         // per local face: region, -1 when in no pair
  int count = 0;
  std::vector<std::vector<int>> neighbours;    // per region: regions it overlaps, sorted, unique
  std::vector<bool> overlaps_itself;           // per region
};

Regions overlap_regions(const SweepChart& chart, const LocalPairs& pairs) {
  const int n = static_cast<int>(chart.faces.size());
  std::vector<bool> overlapping(n, false);
  for (const auto& [a, b] : pairs) overlapping[a] = overlapping[b] = true;
  mesh::DisjointSets sets(n);
  for (const SweepChart::Interior& e : chart.interior)
    if (overlapping[e.a] && overlapping[e.b]) sets.unite(e.a, e.b);
  Regions r;
  r.of.assign(n, -1);
  std::vector<int> region_of_root(n, -1);
  for (int f = 0; f < n; ++f) {
    if (!overlapping[f]) continue;
    int& region = region_of_root[sets.find(f)];
    if (region < 0) region = r.count++;
    r.of[f] = region;
  }
  r.neighbours.resize(r.count);
  r.overlaps_itself.assign(r.count, false);
  for (const auto& [a, b] : pairs) {
    const int x = r.of[a], y = r.of[b];
    if (x == y) {
      r.overlaps_itself[x] = true;
      continue;
    }
    r.neighbours[x].push_back(y);
    r.neighbours[y].push_back(x);
  }
  for (std::vector<int>& list : r.neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return r;
}

// Layer 0 or 1 per region so that overlapping regions differ; empty when there is none
// (a region overlapping itself, or an odd cycle: three layers over one spot).
std::vector<int> two_layers(const Regions& r) {
  std::vector<int> layer(r.count, -1);
  for (int start = 0; start < r.count; ++start) {
    if (r.overlaps_itself[start]) return {};
    if (layer[start] >= 0) continue;
    layer[start] = 0;
    std::deque<int> queue{start};
    while (!queue.empty()) {
      const int x = queue.front();
      queue.pop_front();
      for (int y : r.neighbours[x]) {
        if (layer[y] < 0) {
          layer[y] = 1 - layer[x];
          queue.push_back(y);
        } else if (layer[y] == layer[x]) {
          return {};
        }
      }
    }
  }
  return layer;
}

// Without two layers: the region overlapping the most others (lowest id on ties) against
// those others, which separates at least its pairs; empty when it overlaps itself.
std::vector<int> star_layers(const Regions& r) {
  int centre = -1;
  for (int x = 0; x < r.count; ++x)
    if (!r.overlaps_itself[x] && (centre < 0 || r.neighbours[x].size() > r.neighbours[centre].size())) centre = x;
  if (centre < 0 || r.neighbours[centre].empty()) return {};
  std::vector<int> layer(r.count, -1);
  layer[centre] = 0;
  for (int y : r.neighbours[centre]) layer[y] = 1;
  return layer;
}

// Hop distances from `from` along `next` (-1: not reached).
std::vector<int> hops(const SweepChart& chart, const std::vector<std::vector<int>>& next, int from) {
  std::vector<int> d(chart.faces.size(), -1);
  d[from] = 0;
  std::deque<int> queue{from};
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    for (int g : next[f])
      if (d[g] < 0) d[g] = d[f] + 1, queue.push_back(g);
  }
  return d;
}

int farthest(const std::vector<int>& d) {
  return static_cast<int>(std::max_element(d.begin(), d.end()) - d.begin());  // first on ties
}

// For a region that overlaps itself (a band wound over itself): its two ends, the faces
// nearer to one end than to the other as one layer and the rest as the other, so that a
// cut across the band's middle separates what lies over what.
std::vector<int> halved_region(const SweepChart& chart, const Regions& r) {
  std::vector<int> size(r.count, 0);
  for (int x : r.of)
    if (x >= 0) ++size[x];
  int region = -1;
  for (int x = 0; x < r.count; ++x)
    if (r.overlaps_itself[x] && (region < 0 || size[x] > size[region])) region = x;
  if (region < 0) return {};
  const int n = static_cast<int>(chart.faces.size());
  std::vector<std::vector<int>> next(n);
  for (const SweepChart::Interior& e : chart.interior)
    if (r.of[e.a] == region && r.of[e.b] == region) next[e.a].push_back(e.b), next[e.b].push_back(e.a);
  const int start = static_cast<int>(std::find(r.of.begin(), r.of.end(), region) - r.of.begin());
  const int a = farthest(hops(chart, next, start));
  const std::vector<int> from_a = hops(chart, next, a);
  const std::vector<int> from_b = hops(chart, next, farthest(from_a));
  std::vector<int> layer(n, -1);
  for (int f = 0; f < n; ++f)
    if (r.of[f] == region) layer[f] = from_a[f] < from_b[f] ? 0 : 1;
  return layer;
}

// Per local face: the layer of its region (-1 outside the regions or for regions left out);
// empty when the regions have no layers.
std::vector<int> face_layers(const SweepChart& chart, const LocalPairs& pairs) {
  const Regions regions = overlap_regions(chart, pairs);
  std::vector<int> layer = two_layers(regions);
  if (layer.empty()) layer = star_layers(regions);
  if (layer.empty()) return halved_region(chart, regions);
  std::vector<int> out(chart.faces.size(), -1);
  for (size_t f = 0; f < out.size(); ++f)
    if (regions.of[f] >= 0) out[f] = layer[regions.of[f]];
  return out;
}

class Separator {
 public:
  Separator(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const SeparateOptions& options, SeparateResult& out)
      : mesh_(mesh), uv_(UV), options_(options), out_(out), scratch_(mesh.num_faces(), -1) {}

  // faces: sorted ids of mesh.F; pairs: ids of mesh.F, both in faces.
  void separate(const std::vector<int>& faces, const std::vector<std::pair<int, int>>& pairs) {
    if (pairs.empty()) return out_.pieces.push_back(faces);
    if (out_.cuts >= options_.max_cuts) return grow_regions(faces);
    const SweepChart chart = sweep_chart(mesh_, uv_, faces, "separate_overlaps");
    for (size_t i = 0; i < faces.size(); ++i) scratch_[faces[i]] = static_cast<int>(i);
    LocalPairs local;
    for (const auto& [a, b] : pairs) local.emplace_back(scratch_[a], scratch_[b]);
    const std::vector<int> layer = face_layers(chart, local);
    if (layer.empty()) return grow_regions(faces);
    const std::vector<std::vector<int>> pieces = side_pieces(chart, minimum_cut(chart, layer));
    for (size_t p = 0; p < pieces.size(); ++p)
      for (int f : pieces[p]) scratch_[f] = static_cast<int>(p);
    std::vector<std::vector<std::pair<int, int>>> inside(pieces.size());
    size_t kept = 0;
    for (const auto& [a, b] : pairs)
      if (scratch_[a] == scratch_[b]) inside[scratch_[a]].emplace_back(a, b), ++kept;
    if (kept == pairs.size()) return grow_regions(faces);  // the cut separated nothing
    ++out_.cuts;
    for (size_t p = 0; p < pieces.size(); ++p) separate(pieces[p], inside[p]);
  }

  void grow_regions(const std::vector<int>& faces) {
    out_.status = SeparateStatus::region_grown;
    for (std::vector<int>& piece : split_overlapping(mesh_.F, uv_, faces, options_.overlap).pieces)
      out_.pieces.push_back(std::move(piece));
  }

 private:
  const mesh::TriMesh& mesh_;
  const Eigen::MatrixXd& uv_;
  const SeparateOptions& options_;
  SeparateResult& out_;
  std::vector<int> scratch_;  // per face of mesh.F: local id, then piece, within one call
};

}  // namespace

std::string to_string(SeparateStatus status) {
  switch (status) {
    case SeparateStatus::no_overlap: return "no overlap";
    case SeparateStatus::cut: return "cut";
    case SeparateStatus::region_grown: return "region grown";
  }
  return "unknown";
}

SeparateResult separate_overlaps(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV, const std::vector<int>& faces,
                                 const SeparateOptions& options) {
  SeparateResult out;
  if (faces.empty()) return out;
  const size_t budget = static_cast<size_t>(options.pairs_per_face) * faces.size() + 1024;
  const OverlapPairs found = overlapping_pairs(mesh.F, UV, faces, budget, options.overlap);
  Separator separator(mesh, UV, options, out);
  if (!found.complete) {
    separator.grow_regions(faces);
    return out;
  }
  std::vector<int> sorted = faces;
  std::sort(sorted.begin(), sorted.end());
  if (found.pairs.empty()) {
    out.pieces.push_back(std::move(sorted));
    return out;
  }
  out.status = SeparateStatus::cut;
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [i, j] : found.pairs) pairs.emplace_back(faces[i], faces[j]);
  separator.separate(sorted, pairs);
  return out;
}

}  // namespace atlas
