#pragma once
// Solves with a simplicial LDL^T factor whose elimination tree is split into subtrees that
// run side by side. A column's entries reach only its etree ancestors, so disjoint subtrees
// share no unknowns but those of the tree's top (the columns outside every subtree): each
// subtree sums what it sends there on its own, the sums are added in a fixed order, and the
// result does not depend on how many threads ran it. SparseCholesky solves its row-modified
// factor so (CHOLMOD's simplicial solve runs on one thread): the seam search's predictor
// solves one hundreds of times while the other cores wait.
#include <vector>

namespace abf {

struct TreeSplit {
  std::vector<int> first, last;  // per subtree its columns first..last (postordered), ascending
  std::vector<int> top;          // the other columns, ascending
  std::vector<int> top_slot;     // per column its index in top, -1 in a subtree
};

// Splits the elimination tree (parent per column, -1 at roots; postordered: a subtree's
// columns are consecutive and end at its root) by its columns' entry counts: the subtree
// with the most entries is replaced by its children's until none holds more than
// max(piece_entries, total / max_pieces); the top stays under a tenth of the entries
// (a chain-like tree stays whole). Empty (one subtree, no top) when the tree is not
// postordered.
TreeSplit split_tree(const std::vector<int>& parent, const std::vector<int>& entries, double piece_entries,
                     int max_pieces);

// A simplicial LDL^T factor's columns as CHOLMOD keeps them: column j's nz[j] entries start
// at p[j], the first one its diagonal (D_jj), the others rows below j with L's values.
struct LdlColumns {
  const int* p;
  const int* i;
  const double* x;
  const int* nz;
};

// y := (L D L^T)^-1 y in the factor's own (permuted) order, split as `split` says. False (y
// then garbled) when an entry of L lies outside the tree the split was made on.
bool tree_solve(const TreeSplit& split, const LdlColumns& L, std::vector<double>& y);

// A supernodal L L^T factor as CHOLMOD keeps it: supernode k holds columns super[k] ..
// super[k+1]-1, its row indices at s[pi[k]] .. s[pi[k+1]-1] (its own columns first) and its
// values column-major from x[px[k]], one column of pi[k+1]-pi[k] rows after the other.
struct SupernodalColumns {
  int supernodes;
  const int* super;
  const int* pi;
  const int* px;
  const int* s;
  const double* x;
};

// split_tree over the supernodes (each weighing its entries), and per column its slot among
// the top's columns (-1 in a subtree).
struct SupernodalSplit {
  TreeSplit supernodes;
  std::vector<int> column_slot;
  int top_columns = 0;
};
SupernodalSplit split_supernodes(const SupernodalColumns& L, double piece_entries, int max_pieces);

// y := (L L^T)^-1 y in the factor's own (permuted) order, split as `split` says; false as
// tree_solve's.
bool supernodal_tree_solve(const SupernodalSplit& split, const SupernodalColumns& L, std::vector<double>& y);

}  // namespace abf
