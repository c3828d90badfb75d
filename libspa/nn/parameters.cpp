#include "spa/nn/parameters.hpp"

#include <algorithm>
#include <stdexcept>

namespace spa::nn {

std::int64_t Parameters::add(std::string name, std::int64_t rows, std::int64_t cols) {
  if (rows < 1 || cols < 1)
    throw std::invalid_argument("Parameters::add: tensor '" + name + "' has shape [" +
                                std::to_string(rows) + ", " + std::to_string(cols) +
                                "], expected both >= 1");
  for (const auto& t : tensors_)
    if (t.name == name)
      throw std::invalid_argument("Parameters::add: a tensor '" + name + "' exists already");
  const std::int64_t offset = size();
  tensors_.push_back({std::move(name), rows, cols, offset});
  values_.resize(static_cast<std::size_t>(offset + groups_ * rows * cols), 0.0f);
  grads_.resize(values_.size(), 0.0f);
  return static_cast<std::int64_t>(tensors_.size()) - 1;
}

const ParamTensor& Parameters::tensor(const std::string& name) const {
  for (const auto& t : tensors_)
    if (t.name == name) return t;
  std::string names;
  for (const auto& t : tensors_) names += (names.empty() ? "" : ", ") + t.name;
  throw std::invalid_argument("no parameter tensor '" + name + "'; there are: " + names);
}

std::vector<AgentSegment> Parameters::segments() const {
  std::vector<AgentSegment> out;
  for (const auto& t : tensors_) out.push_back({t.offset, t.per_group()});
  return out;
}

void Parameters::copy_values_from(const Parameters& other) {
  bool same = groups_ == other.groups_ && tensors_.size() == other.tensors_.size();
  for (std::size_t k = 0; same && k < tensors_.size(); ++k)
    same = tensors_[k].name == other.tensors_[k].name && tensors_[k].rows == other.tensors_[k].rows &&
           tensors_[k].cols == other.tensors_[k].cols;
  if (!same) throw std::invalid_argument("Parameters::copy_values_from: the tensors differ");
  std::copy(other.values_.begin(), other.values_.end(), values_.begin());
}

void Parameters::average_shared_grads(std::int64_t agents) {
  if (groups_ != 1 || agents == 1) return;
  const float inv = 1.0f / static_cast<float>(agents);
  for (float& g : grads_) g *= inv;
}

}  // namespace spa::nn
