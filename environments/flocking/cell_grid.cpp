#include "spa/flocking/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spa {

void CellGrid::build(const Eigen::ArrayX2d& positions, double min_cell) {
  if (!(min_cell > 0.0) || !std::isfinite(min_cell))
    throw std::invalid_argument("CellGrid: min_cell must be a finite number > 0");
  n_ = static_cast<int>(positions.rows());
  x0_ = n_ ? positions.col(0).minCoeff() : 0.0;
  y0_ = n_ ? positions.col(1).minCoeff() : 0.0;
  const double w = n_ ? positions.col(0).maxCoeff() - x0_ : 0.0;
  const double h = n_ ? positions.col(1).maxCoeff() - y0_ : 0.0;
  if (!std::isfinite(w) || !std::isfinite(h)) {
    // a position that is not a number: one cell, so that every pair is a candidate and the
    // caller's exact tests decide as the all-pairs loop does
    cell_ = std::numeric_limits<double>::infinity();
    cols_ = rows_ = 1;
  } else {
    // about one agent per cell over the flock's bounding box, never below min_cell
    cell_ = std::max(min_cell, std::sqrt(w * h / std::max(n_, 1)));
    auto fit = [&] {
      cols_ = static_cast<int>(w / cell_) + 1;
      rows_ = static_cast<int>(h / cell_) + 1;
    };
    fit();
    // a thin, long flock: fewer, larger cells rather than a grid mostly empty
    while (static_cast<long>(cols_) * rows_ > 4L * n_ + 16) {
      cell_ *= 2.0;
      fit();
    }
  }
  const int cells = cols_ * rows_;
  cell_of_.resize(static_cast<std::size_t>(n_));
  start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (int i = 0; i < n_; ++i) {
    cell_of_[i] = cell_index(positions(i, 0), positions(i, 1));
    ++start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  }
  for (int c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  // a counting sort that keeps the index order within each cell
  order_.resize(static_cast<std::size_t>(n_));
  std::vector<int>& next = scratch_;
  next.assign(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n_; ++i) order_[static_cast<std::size_t>(next[cell_of_[i]]++)] = i;
}

int CellGrid::cell_index(double x, double y) const {
  auto bin = [&](double v, double origin, int count) {
    const double q = (v - origin) / cell_;
    return q >= count - 1 ? count - 1 : (q > 0.0 ? static_cast<int>(q) : 0);
  };
  return bin(x, x0_, cols_) + cols_ * bin(y, y0_, rows_);
}

void CellGrid::candidate_pairs(std::vector<std::pair<int, int>>& out) const {
  // each cell with itself and with four of its eight neighbours (east, north-west, north,
  // north-east): every touching pair of cells once
  constexpr int kForward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < rows_; ++cy)
    for (int cx = 0; cx < cols_; ++cx) {
      const int c = cx + cols_ * cy;
      for (int a = start_[c]; a < start_[c + 1]; ++a)
        for (int b = a + 1; b < start_[c + 1]; ++b) out.emplace_back(order_[a], order_[b]);
      for (const auto& d : kForward) {
        const int nx = cx + d[0], ny = cy + d[1];
        if (nx < 0 || nx >= cols_ || ny >= rows_) continue;
        const int o = nx + cols_ * ny;
        for (int a = start_[c]; a < start_[c + 1]; ++a)
          for (int b = start_[o]; b < start_[o + 1]; ++b) {
            const int i = order_[a], j = order_[b];
            out.emplace_back(std::min(i, j), std::max(i, j));
          }
      }
    }
}

int CellGrid::nearest(const Eigen::ArrayX2d& positions, int i, int k,
                      std::vector<std::pair<double, int>>& out) const {
  out.clear();
  const int seen = std::min(k, n_ - 1);
  if (seen <= 0) return 0;
  const int cx = cell_of_[i] % cols_, cy = cell_of_[i] / cols_;
  auto visit = [&](int x, int y) {
    if (x < 0 || x >= cols_ || y < 0 || y >= rows_) return;
    const int c = x + cols_ * y;
    for (int a = start_[c]; a < start_[c + 1]; ++a)
      if (order_[a] != i) out.emplace_back(squared_distance(positions, i, order_[a]), order_[a]);
  };
  for (int ring = 0;; ++ring) {
    if (ring == 0) {
      visit(cx, cy);
    } else {
      for (int x = cx - ring; x <= cx + ring; ++x) {
        visit(x, cy - ring);
        visit(x, cy + ring);
      }
      for (int y = cy - ring + 1; y <= cy + ring - 1; ++y) {
        visit(cx - ring, y);
        visit(cx + ring, y);
      }
    }
    const bool covered = cx - ring <= 0 && cy - ring <= 0 && cx + ring >= cols_ - 1 &&
                         cy + ring >= rows_ - 1;
    if (static_cast<int>(out.size()) < seen) {
      if (covered) break;  // not reached: seen <= n - 1 others, all visited once covered
      continue;
    }
    std::partial_sort(out.begin(), out.begin() + seen, out.end());
    // an agent outside the (2 ring + 1)^2 block around i's cell is at least ring cells away;
    // the margin covers the rounding of a position's cell, so that no such agent can rank or tie
    const double bound = ring * cell_;
    if (covered || out[static_cast<std::size_t>(seen) - 1].first < bound * bound * (1.0 - 1e-9))
      break;
  }
  return seen;
}

}  // namespace spa
