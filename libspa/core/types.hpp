#pragma once
// Plain data shared by environments, policies, learners and the evaluator.

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace spa {

/// Row-major array, one row per agent: observations [n_agents, obs_dim], actions [n_agents, act_dim].
/// Row-major so that a row is contiguous and a whole array can be copied into a tensor at once.
using AgentArray = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A named run of components of a box: [offset, offset + size).
struct Slice {
  std::string name;
  int offset = 0;
  int size = 0;
  /// > 0: the slice is a set of `members` records of size / members values each (e.g. an
  /// agent's neighbours), the last value of a record its presence flag (1 a member, 0 padding),
  /// so that a reader may pool over the records in any order and skip the padding.
  int members = 0;
  int member_size() const { return members > 0 ? size / members : size; }
};

/// A box space for one agent: component k lies in [low[k], high[k]].
struct BoxSpec {
  std::vector<double> low;
  std::vector<double> high;
  /// Components that wrap from high back to low (an angle over pi); empty: none do.
  std::vector<bool> periodic;
  /// The fields of the box by name, in order (e.g. an observation's "target", "rays"); empty
  /// where the env names none. Readers find a field by name, not by offset.
  std::vector<Slice> slices;
  int dim() const { return static_cast<int>(low.size()); }
  /// The slice that is a set of records (Slice::members > 0), or an empty Slice when none is.
  Slice set_slice() const {
    for (const Slice& s : slices)
      if (s.members > 0) return s;
    return {};
  }
  /// The slice called `name`; std::out_of_range naming it and the names there are otherwise.
  const Slice& slice(const std::string& name) const {
    for (const Slice& s : slices)
      if (s.name == name) return s;
    std::string names;
    for (const Slice& s : slices) names += (names.empty() ? "" : ", ") + s.name;
    throw std::out_of_range("no slice '" + name + "' in this box (it has: " +
                            (names.empty() ? std::string("none") : names) + ")");
  }
};

/// A column of StepResult::info and how one episode reduces it to a number.
struct InfoSpec {
  enum class Reduce : std::uint8_t {
    kMeanOverAgentSteps,  ///< mean over the episode's steps and agents
    kSumOverAgentSteps,   ///< sum over the episode's steps and agents
  };
  std::string name;
  Reduce reduce = Reduce::kMeanOverAgentSteps;
};

/// One metric of an env's evaluation table: over episodes, the mean of a per-episode number.
struct MetricSpec {
  enum class Of : std::uint8_t {
    kOutcomeRate,  ///< 1 if the episode ended with outcome `index`, else 0
    kReturn,       ///< mean over agents of the undiscounted return
    kLength,       ///< steps
    kInfo,         ///< info column `index`, reduced as its InfoSpec says
  };
  /// Which way is better, for tables that mark the best (a report's bold): more, less, or
  /// neither (a length, a force: fewer is not better).
  enum class Better : std::uint8_t { kNeither, kHigher, kLower };
  std::string name;
  Of of = Of::kReturn;
  int index = 0;  ///< the outcome code (kOutcomeRate) or the info column (kInfo); else unused
  Better better = Better::kNeither;
};

/// What an env reports besides observations and rewards, and how the evaluator reads it. The
/// env owns the meaning (which outcomes exist, what its info measures); spa::core only counts,
/// sums and averages.
struct EpisodeSpec {
  /// Names of the StepResult::outcome codes; code 0 is the running state of an unfinished
  /// episode. These names go into CSV files, so an env keeps them stable.
  std::vector<std::string> outcomes;
  /// The code that training progress counts as a success; -1: the env has no such outcome.
  int success_outcome = -1;
  std::vector<std::string> reward_terms;  ///< StepResult::reward_terms' columns (may be empty)
  std::vector<InfoSpec> info;             ///< StepResult::info's columns (may be empty)
  std::vector<MetricSpec> metrics;        ///< the evaluation table, in its order

  /// Throws std::invalid_argument naming the first problem: no outcomes, an index out of range,
  /// an empty or repeated name.
  void validate() const;
  /// The outcome's name; std::out_of_range naming the code when it is not one.
  const std::string& outcome_name(int code) const;
  /// The names of `metrics`, in order.
  std::vector<std::string> metric_names() const;
};

/// What one env step returns. Owned by the env and overwritten by the next step.
struct StepResult {
  AgentArray observations;     ///< [n_agents, obs_dim], after the move
  Eigen::ArrayXd rewards;      ///< [n_agents], the weighted sum of the terms
  AgentArray reward_terms;     ///< [n_agents, spec's reward_terms]: the reward's unweighted terms
  AgentArray info;             ///< [n_agents, spec's info]: what the env measures per agent and step
  bool terminated = false;     ///< the episode ended in a terminal state (no bootstrap)
  bool truncated = false;      ///< the episode ran out of time (the critic bootstraps)
  int outcome = 0;             ///< a code of the env's EpisodeSpec::outcomes; 0 = running
  int t = 0;                   ///< steps taken in this episode, including this one
};

}  // namespace spa
