#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <set>
#include <utility>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/flocking/cell_grid.hpp"

namespace {

using spa::CellGrid;

// what the all-pairs search gives: every other agent, partially sorted by (d^2, index)
std::vector<std::pair<double, int>> brute_nearest(const Eigen::ArrayX2d& p, int i, int k) {
  std::vector<std::pair<double, int>> all;
  for (int j = 0; j < p.rows(); ++j)
    if (j != i) all.emplace_back(spa::squared_distance(p, i, j), j);
  const int seen = std::min<int>(k, static_cast<int>(all.size()));
  std::partial_sort(all.begin(), all.begin() + seen, all.end());
  all.resize(static_cast<std::size_t>(seen));
  return all;
}

// positions of a few shapes the env produces or could: a spread flock, a tight cluster, a line,
// a lattice (many exact ties), agents on one point
Eigen::ArrayX2d layout(int shape, int n, spa::Rng& rng) {
  Eigen::ArrayX2d p(n, 2);
  for (int i = 0; i < n; ++i) {
    switch (shape) {
      case 0: p.row(i) << rng.uniform(0.0, 700.0), rng.uniform(0.0, 700.0); break;
      case 1: p.row(i) << 300.0 + rng.uniform(0.0, 25.0), 300.0 + rng.uniform(0.0, 25.0); break;
      case 2: p.row(i) << rng.uniform(0.0, 700.0), 100.0; break;
      case 3: p.row(i) << 15.0 * (i % 7), 15.0 * (i / 7); break;
      default: p.row(i) << 50.0, 50.0; break;
    }
  }
  return p;
}

}  // namespace

TEST_CASE("cell grid: four agents by hand", "[cell_grid]") {
  // cells of 10 px: (0, 0) and (4, 0) share a cell, (12, 0) touches it, (35, 35) is alone
  Eigen::ArrayX2d p(4, 2);
  p << 0, 0, 4, 0, 12, 0, 35, 35;
  CellGrid grid;
  grid.build(p, 10.0);
  CHECK(grid.cell() >= 10.0);
  std::vector<std::pair<int, int>> pairs;
  grid.candidate_pairs(pairs);
  std::sort(pairs.begin(), pairs.end());
  // the pairs nearer than 10 px, (0, 1) and (1, 2), are candidates; (0, 3) is not
  CHECK(std::binary_search(pairs.begin(), pairs.end(), std::make_pair(0, 1)));
  CHECK(std::binary_search(pairs.begin(), pairs.end(), std::make_pair(1, 2)));
  CHECK_FALSE(std::binary_search(pairs.begin(), pairs.end(), std::make_pair(0, 3)));
  std::vector<std::pair<double, int>> out;
  REQUIRE(grid.nearest(p, 0, 2, out) == 2);
  CHECK(out[0] == std::make_pair(16.0, 1));
  CHECK(out[1] == std::make_pair(144.0, 2));
  REQUIRE(grid.nearest(p, 3, 1, out) == 1);
  CHECK(out[0] == std::make_pair(23.0 * 23.0 + 35.0 * 35.0, 2));  // the far agent still finds one
  CHECK(grid.nearest(p, 0, 0, out) == 0);
  CHECK(grid.nearest(p, 0, 9, out) == 3);  // at most the n - 1 others
}

TEST_CASE("cell grid: the same k nearest, to the bit, as the all-pairs search", "[cell_grid]") {
  spa::Rng rng(17);
  CellGrid grid;
  std::vector<std::pair<double, int>> out;
  for (int shape = 0; shape < 5; ++shape)
    for (const int n : {1, 2, 5, 24, 48, 97}) {
      const Eigen::ArrayX2d p = layout(shape, n, rng);
      for (const double min_cell : {8.0, 20.0, 60.0}) {
        grid.build(p, min_cell);
        for (int i = 0; i < n; ++i)
          for (const int k : {1, 4, 7, n - 1, n + 3}) {
            const int seen = grid.nearest(p, i, k, out);
            const auto expected = brute_nearest(p, i, k);
            REQUIRE(seen == static_cast<int>(expected.size()));
            out.resize(static_cast<std::size_t>(seen));
            INFO("shape " << shape << ", n " << n << ", cell " << min_cell << ", agent " << i << ", k " << k);
            REQUIRE(out == expected);
          }
      }
    }
}

TEST_CASE("cell grid: every pair nearer than the cell is a candidate, each once", "[cell_grid]") {
  spa::Rng rng(5);
  CellGrid grid;
  std::vector<std::pair<int, int>> pairs;
  for (int shape = 0; shape < 5; ++shape)
    for (const int n : {2, 24, 48, 97}) {
      const Eigen::ArrayX2d p = layout(shape, n, rng);
      const double min_cell = 20.0;
      grid.build(p, min_cell);
      pairs.clear();
      grid.candidate_pairs(pairs);
      const std::set<std::pair<int, int>> unique(pairs.begin(), pairs.end());
      CHECK(unique.size() == pairs.size());
      for (const auto& [i, j] : pairs) REQUIRE(i < j);
      int close = 0;
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
          if (spa::squared_distance(p, i, j) < min_cell * min_cell) {
            ++close;
            INFO("shape " << shape << ", n " << n << ", pair " << i << ", " << j);
            REQUIRE(unique.count({i, j}) == 1);
          }
      if (n >= 24 && (shape == 1 || shape == 3 || shape == 4)) CHECK(close > 0);  // the test saw close pairs
      // and the grid skips far pairs: in a spread flock most are not candidates
      if (shape == 0 && n >= 48) CHECK(pairs.size() < static_cast<std::size_t>(n * (n - 1) / 4));
    }
}

TEST_CASE("cell grid: refuses a cell that is not a positive number", "[cell_grid]") {
  CellGrid grid;
  Eigen::ArrayX2d p(2, 2);
  p << 0, 0, 1, 1;
  CHECK_THROWS_AS(grid.build(p, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(grid.build(p, std::nan("")), std::invalid_argument);
}
