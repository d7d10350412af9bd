#include "abf/coordinate_dissection.h"

#include <algorithm>
#include <stdexcept>

namespace abf {
namespace {

// Each axis's order of all nodes, as a rank per node: by that coordinate, ties broken by
// the other coordinates (cyclically), then by index, so a split follows a straight line and
// its separator stays one vertex thick on a grid column. The medians compare ranks: sorting
// contiguous keys once is far cheaper than reading scattered positions in every comparison
// of every level.
std::vector<std::vector<int>> axis_ranks(const Eigen::MatrixXd& positions) {
  const int n = static_cast<int>(positions.rows());
  const Eigen::Index dims = positions.cols();
  std::vector<std::vector<int>> axis_rank(static_cast<size_t>(dims), std::vector<int>(n));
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
  return axis_rank;
}

// A part: a range of `order`. Split into [lower | upper | separator] (the separator taken
// from the upper half); both halves are numbered before their separator.
struct Task {
  int begin, end;
  int separator_begin;  // >= 0: the halves are done, number the separator [separator_begin, end)
};

class Dissection {
 public:
  Dissection(const std::vector<int>& start, const std::vector<int>& adjacency, const Eigen::MatrixXd& positions)
      : start_(start), adjacency_(adjacency), axis_rank_(axis_ranks(positions)),
        n_(static_cast<int>(positions.rows())), order_(n_), set_(n_, -1), part_(n_, -1) {
    for (int i = 0; i < n_; ++i) order_[i] = i;
  }

  // An explicit stack: degenerate splits could recurse deeper than the 20 levels of 1M nodes.
  std::vector<int> run(int leaf_size) {
    std::vector<Task> stack = {{0, n_, -1}};
    while (!stack.empty()) {
      const Task task = stack.back();
      stack.pop_back();
      if (task.separator_begin >= 0) {
        number(task.separator_begin, task.end);
      } else if (task.end - task.begin <= leaf_size) {
        number(task.begin, task.end);
      } else {
        split(task, stack);
      }
    }
    return set_;
  }

 private:
  void number(int begin, int end) {
    for (int i = begin; i < end; ++i) set_[order_[i]] = next_set_;
    ++next_set_;
  }

  bool touches(int v, int other) const {
    for (int p = start_[v]; p < start_[v + 1]; ++p)
      if (part_[adjacency_[p]] == other) return true;
    return false;
  }

  // Median split of the task along axis; the upper half's vertices with a neighbour in the
  // lower half count as the separator. Returns their number.
  int split_along(const Task& task, Eigen::Index axis) {
    const std::vector<int>& rank = axis_rank_[axis];
    const int middle = task.begin + (task.end - task.begin) / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + middle, order_.begin() + task.end,
                     [&](int a, int b) { return rank[a] < rank[b]; });
    lower_ = next_part_++;
    const int upper = next_part_++;
    for (int i = task.begin; i < task.end; ++i) part_[order_[i]] = i < middle ? lower_ : upper;
    int on_separator = 0;
    for (int i = middle; i < task.end; ++i) on_separator += touches(order_[i], lower_);
    return on_separator;
  }

  // The axis with the smallest separator (on a dome, rings and meridians differ), left split.
  void split_best_axis(const Task& task) {
    const Eigen::Index dims = static_cast<Eigen::Index>(axis_rank_.size());
    Eigen::Index best_axis = 0;
    int best = -1;
    for (Eigen::Index axis = 0; axis < dims; ++axis) {
      const int on_separator = split_along(task, axis);
      if (best < 0 || on_separator < best) best = on_separator, best_axis = axis;
    }
    if (best_axis != dims - 1) split_along(task, best_axis);  // the last split tried is still in place
  }

  // Reorders the split task's range as [lower half | upper half | separator], each stably;
  // returns the sizes of the two halves without the separator.
  std::pair<int, int> reorder(const Task& task) {
    const int size = task.end - task.begin, middle = task.begin + size / 2;
    std::vector<int> key(static_cast<size_t>(size));
    for (int i = task.begin; i < task.end; ++i)
      key[i - task.begin] = i < middle ? 0 : (touches(order_[i], lower_) ? 2 : 1);
    std::vector<int> sorted(static_cast<size_t>(size));
    int count[3] = {0, 0, 0};
    for (int k : key) ++count[k];
    int offset[3] = {0, count[0], count[0] + count[1]};
    for (int i = task.begin; i < task.end; ++i) sorted[offset[key[i - task.begin]]++] = order_[i];
    std::copy(sorted.begin(), sorted.end(), order_.begin() + task.begin);
    return {count[0], count[1]};
  }

  void split(const Task& task, std::vector<Task>& stack) {
    split_best_axis(task);
    const auto [lower_size, upper_size] = reorder(task);
    if (lower_size == 0 || upper_size == 0) {
      number(task.begin, task.end);  // a whole half touches the other (a tiny or degenerate part)
      return;
    }
    const int upper_begin = task.begin + lower_size, separator = upper_begin + upper_size;
    stack.push_back({task.begin, task.end, separator});  // separator, after both halves
    stack.push_back({upper_begin, separator, -1});       // upper half (minus separator)
    stack.push_back({task.begin, upper_begin, -1});      // lower half (minus separator), first
  }

  const std::vector<int>& start_;
  const std::vector<int>& adjacency_;
  const std::vector<std::vector<int>> axis_rank_;
  const int n_;
  std::vector<int> order_, set_, part_;
  int next_set_ = 0, next_part_ = 0;
  int lower_ = -1;  // the lower half's part id of the last split
};

}  // namespace

std::vector<int> coordinate_dissection(const std::vector<int>& start, const std::vector<int>& adjacency,
                                       const Eigen::MatrixXd& positions, int leaf_size) {
  const int n = static_cast<int>(start.size()) - 1;
  if (n < 0 || positions.rows() != n || positions.cols() < 1)
    throw std::invalid_argument("abf::coordinate_dissection: positions must have one row per node");
  return Dissection(start, adjacency, positions).run(std::max(leaf_size, 1));
}

}  // namespace abf
