#pragma once
// The agents binned into square cells, so that the env's close-range queries (the pairs nearer
// than a radius, the k nearest of an agent) visit the nearby agents instead of all n - 1. Rebuilt
// from the positions at every step, in O(n + cells). The queries return candidates only: the
// caller applies the same exact test, on the same numbers, as its all-pairs loop, so that the
// results are the same bits (docs/env.md, "Pair search").

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace spa {

/// |p_j - p_i|^2 of two rows of positions: the one expression both pair searches compare, so that
/// they rank and cull on the same bits.
inline double squared_distance(const Eigen::ArrayX2d& positions, int i, int j) {
  const double dx = positions(j, 0) - positions(i, 0);
  const double dy = positions(j, 1) - positions(i, 1);
  return dx * dx + dy * dy;
}

class CellGrid {
 public:
  /// Bins the rows of positions ([n, 2]) into cells of side at least min_cell, about one agent
  /// per cell: a pair closer than min_cell is then always in the same or touching cells.
  void build(const Eigen::ArrayX2d& positions, double min_cell);

  /// Every pair (i, j), i < j, of agents in the same or touching cells: a superset of the pairs
  /// closer than build's min_cell, appended to out in no particular order.
  void candidate_pairs(std::vector<std::pair<int, int>>& out) const;

  /// The k nearest others of agent i, as (squared distance, index), sorted by that pair (ties:
  /// lower index first), in out[0 .. returned count): what a partial sort of all n - 1 others
  /// gives, on the same squared distances. Returns min(k, n - 1).
  int nearest(const Eigen::ArrayX2d& positions, int i, int k,
              std::vector<std::pair<double, int>>& out) const;

  double cell() const { return cell_; }

 private:
  int cell_index(double x, double y) const;

  double cell_ = 0.0, x0_ = 0.0, y0_ = 0.0;
  int cols_ = 0, rows_ = 0, n_ = 0;
  std::vector<int> cell_of_;  ///< [n] each agent's cell
  std::vector<int> start_;    ///< [cells + 1] first slot of each cell in order_
  std::vector<int> order_;    ///< [n] agents by cell, ascending index within a cell
  std::vector<int> scratch_;  ///< build's fill cursor per cell
};

}  // namespace spa
