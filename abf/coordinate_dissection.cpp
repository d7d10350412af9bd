#include "abf/coordinate_dissection.h"

#include <algorithm>
#include <stdexcept>

namespace abf {

std::vector<int> coordinate_dissection(const std::vector<int>& start, const std::vector<int>& adjacency,
                                       const Eigen::MatrixXd& positions, int leaf_size) {
  const int n = static_cast<int>(start.size()) - 1;
  if (n < 0 || positions.rows() != n || positions.cols() < 1)
    throw std::invalid_argument("abf::coordinate_dissection: positions must have one row per node");
  leaf_size = std::max(leaf_size, 1);
  std::vector<int> order(n), set(n, -1), part(n, -1);
  for (int i = 0; i < n; ++i) order[i] = i;

  // Each axis's order of all nodes, as a rank per node: by that coordinate, ties broken by
  // the other coordinates (cyclically), then by index, so a split follows a straight line and
  // its separator stays one vertex thick on a grid column. The medians below compare ranks:
  // sorting contiguous keys once is far cheaper than reading scattered positions in every
  // comparison of every level (a 500K-vertex graph: 0.5 s of comparisons before).
  const Eigen::Index dims = positions.cols();
  std::vector<std::vector<int>> axis_rank(static_cast<size_t>(dims), std::vector<int>(n));
  {
    struct Key {
      double c[3];
      int node;
    };
    std::vector<Key> keys(static_cast<size_t>(n));
    for (Eigen::Index axis = 0; axis < dims; ++axis) {
      for (int v = 0; v < n; ++v) {
        keys[v].node = v;
        for (int k = 0; k < 3; ++k) keys[v].c[k] = k < dims ? positions(v, (axis + k) % dims) : 0.0;
      }
      std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
        for (int k = 0; k < 3; ++k)
          if (a.c[k] != b.c[k]) return a.c[k] < b.c[k];
        return a.node < b.node;
      });
      for (int r = 0; r < n; ++r) axis_rank[axis][keys[r].node] = r;
    }
  }

  // Parts are ranges of `order`, split into [lower | upper | separator] (the separator
  // taken from the upper half); both halves are numbered before their separator. An
  // explicit stack: degenerate splits could recurse deeper than the 20 levels of 1M nodes.
  struct Task {
    int begin, end;
    int separator_begin;  // >= 0: the halves are done, number the separator [separator_begin, end)
  };
  std::vector<Task> stack = {{0, n, -1}};
  int next_set = 0, next_part = 0;
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    if (task.separator_begin >= 0) {
      for (int i = task.separator_begin; i < task.end; ++i) set[order[i]] = next_set;
      ++next_set;
      continue;
    }
    const int size = task.end - task.begin;
    if (size <= leaf_size) {
      for (int i = task.begin; i < task.end; ++i) set[order[i]] = next_set;
      ++next_set;
      continue;
    }
    // Split at the median along each axis and keep the axis with the smallest separator (on
    // a dome, rings and meridians differ). Separator: the upper half's vertices with a
    // neighbour in the lower half.
    const int middle = task.begin + size / 2;
    int lower = -1;
    auto touches = [&](int v, int other) {
      for (int p = start[v]; p < start[v + 1]; ++p)
        if (part[adjacency[p]] == other) return true;
      return false;
    };
    auto split = [&](Eigen::Index axis) {
      const std::vector<int>& rank = axis_rank[axis];
      std::nth_element(order.begin() + task.begin, order.begin() + middle, order.begin() + task.end,
                       [&](int a, int b) { return rank[a] < rank[b]; });
      lower = next_part++;
      const int upper = next_part++;
      for (int i = task.begin; i < task.end; ++i) part[order[i]] = i < middle ? lower : upper;
      int on_separator = 0;
      for (int i = middle; i < task.end; ++i) on_separator += touches(order[i], lower);
      return on_separator;
    };
    Eigen::Index best_axis = 0;
    int best = -1;
    for (Eigen::Index axis = 0; axis < dims; ++axis) {
      const int on_separator = split(axis);
      if (best < 0 || on_separator < best) best = on_separator, best_axis = axis;
    }
    if (best_axis != dims - 1) split(best_axis);  // the last split tried is still in place
    // Reorder the range as [lower half | upper half | separator], each stably.
    std::vector<int> key(static_cast<size_t>(size));
    for (int i = task.begin; i < task.end; ++i)
      key[i - task.begin] = i < middle ? 0 : (touches(order[i], lower) ? 2 : 1);
    std::vector<int> sorted(static_cast<size_t>(size));
    int count[3] = {0, 0, 0};
    for (int k : key) ++count[k];
    int offset[3] = {0, count[0], count[0] + count[1]};
    for (int i = task.begin; i < task.end; ++i) sorted[offset[key[i - task.begin]]++] = order[i];
    std::copy(sorted.begin(), sorted.end(), order.begin() + task.begin);
    const int upper_begin = task.begin + count[0], write = upper_begin + count[1];
    if (count[0] == 0 || count[1] == 0) {
      // A whole half touches the other (a tiny or degenerate part): stop here.
      for (int i = task.begin; i < task.end; ++i) set[order[i]] = next_set;
      ++next_set;
      continue;
    }
    stack.push_back({task.begin, task.end, write});  // separator, after both halves
    stack.push_back({upper_begin, write, -1});       // upper half (minus separator)
    stack.push_back({task.begin, upper_begin, -1});  // lower half (minus separator), first
  }
  return set;
}

}  // namespace abf
