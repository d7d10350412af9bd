#pragma once
// Union-find with path halving and union by size, shared by the Kruskal steps of
// steiner_tree, cut_graph, the corner grouping of cut_mesh and the charts of every
// prediction. Which element is a set's root is unspecified: callers number sets by first
// occurrence, so their results do not depend on it.
#include <numeric>
#include <utility>
#include <vector>

namespace mesh {

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Joins the sets of a and b; false when they were one set already.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] > size_[b]) std::swap(a, b);  // the smaller tree goes under: paths stay short
    parent_[a] = b;
    size_[b] += size_[a];
    return true;
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

}  // namespace mesh
