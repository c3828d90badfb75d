#include "spa/core/types.hpp"

#include <set>
#include <stdexcept>

namespace spa {

namespace {

// the names become CSV headers and cells, written unquoted
void check_names(const std::vector<std::string>& names, const char* what) {
  std::set<std::string> seen;
  for (const auto& name : names) {
    if (name.empty()) throw std::invalid_argument(std::string("episode spec: an empty ") + what + " name");
    if (name.find_first_of(",\"\r\n") != std::string::npos)
      throw std::invalid_argument(std::string("episode spec: ") + what + " \"" + name +
                                  "\": expected a name without commas, quotes or line breaks");
    if (!seen.insert(name).second)
      throw std::invalid_argument(std::string("episode spec: ") + what + " \"" + name + "\" appears twice");
  }
}

}  // namespace

void EpisodeSpec::validate() const {
  if (outcomes.empty())
    throw std::invalid_argument("episode spec: no outcomes (code 0, the running state, is needed)");
  check_names(outcomes, "outcome");
  check_names(reward_terms, "reward term");
  std::vector<std::string> info_names;
  for (const auto& c : info) info_names.push_back(c.name);
  check_names(info_names, "info column");
  for (const auto& name : info_names)
    if (name == "seed" || name == "outcome" || name == "length" || name == "return")
      throw std::invalid_argument("episode spec: info column \"" + name +
                                  "\" would repeat a column episodes.csv always has");
  check_names(metric_names(), "metric");
  const int n_outcomes = static_cast<int>(outcomes.size());
  if (success_outcome < -1 || success_outcome == 0 || success_outcome >= n_outcomes)
    throw std::invalid_argument("episode spec: success_outcome = " + std::to_string(success_outcome) +
                                ", expected -1 (none) or a finishing outcome code in [1, " +
                                std::to_string(n_outcomes - 1) + "]");
  for (const auto& m : metrics) {
    const bool rate = m.of == MetricSpec::Of::kOutcomeRate;
    if (rate && (m.index < 1 || m.index >= n_outcomes))
      throw std::invalid_argument("episode spec: metric \"" + m.name + "\" counts outcome " +
                                  std::to_string(m.index) + ", expected a finishing outcome code in [1, " +
                                  std::to_string(n_outcomes - 1) + "]");
    if (m.of == MetricSpec::Of::kInfo && (m.index < 0 || m.index >= static_cast<int>(info.size())))
      throw std::invalid_argument("episode spec: metric \"" + m.name + "\" reads info column " +
                                  std::to_string(m.index) + ", expected one in [0, " +
                                  std::to_string(info.size()) + ")");
  }
}

const std::string& EpisodeSpec::outcome_name(int code) const {
  if (code < 0 || code >= static_cast<int>(outcomes.size()))
    throw std::out_of_range("outcome code " + std::to_string(code) + " is not one of the env's " +
                            std::to_string(outcomes.size()) + " outcomes");
  return outcomes[static_cast<std::size_t>(code)];
}

std::vector<std::string> EpisodeSpec::metric_names() const {
  std::vector<std::string> names;
  names.reserve(metrics.size());
  for (const auto& m : metrics) names.push_back(m.name);
  return names;
}

}  // namespace spa
