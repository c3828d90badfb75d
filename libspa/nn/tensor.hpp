#pragma once
// The one buffer type of the network runtime: [groups, rows, cols] floats, row-major, group g's
// rows x cols one contiguous block. A group is an agent (each agent its own network, its own
// mini-batch); one network shared by all agents is one group. Plain data, no torch: the layers
// (layers.hpp) read and write these, the learners fill them from the replay buffer.

#include <cstdint>
#include <cstring>
#include <vector>

namespace spa::nn {

struct Tensor3 {
  std::vector<float> data;
  std::int64_t groups = 0, rows = 0, cols = 0;

  Tensor3() = default;
  Tensor3(std::int64_t g, std::int64_t r, std::int64_t c) { resize(g, r, c); }

  /// Reshapes, keeping the storage when the size is unchanged (a training step allocates
  /// nothing after its first); new elements are zero.
  void resize(std::int64_t g, std::int64_t r, std::int64_t c) {
    groups = g;
    rows = r;
    cols = c;
    data.resize(static_cast<std::size_t>(g * r * c));
  }
  std::int64_t size() const { return groups * rows * cols; }
  float* group(std::int64_t g) { return data.data() + g * rows * cols; }
  const float* group(std::int64_t g) const { return data.data() + g * rows * cols; }
  float* row(std::int64_t g, std::int64_t r) { return group(g) + r * cols; }
  const float* row(std::int64_t g, std::int64_t r) const { return group(g) + r * cols; }
  float& at(std::int64_t g, std::int64_t r, std::int64_t c) { return row(g, r)[c]; }
  float at(std::int64_t g, std::int64_t r, std::int64_t c) const { return row(g, r)[c]; }
};

/// Copies `count` floats from src into columns [col, col + count) of row r of group g: how a
/// batch is assembled from the replay buffer's rows and the networks' outputs.
inline void set_columns(Tensor3& dst, std::int64_t g, std::int64_t r, std::int64_t col,
                        const float* src, std::int64_t count) {
  std::memcpy(dst.row(g, r) + col, src, static_cast<std::size_t>(count) * sizeof(float));
}

/// Copies group g of src into rows [row, row + src.rows) of group g of dst (same columns).
inline void set_rows(Tensor3& dst, std::int64_t g, std::int64_t row, const Tensor3& src) {
  std::memcpy(dst.row(g, row), src.group(g), static_cast<std::size_t>(src.rows * src.cols) * sizeof(float));
}

}  // namespace spa::nn
