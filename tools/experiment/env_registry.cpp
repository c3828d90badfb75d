#include "spa/experiment/env_registry.hpp"

#include <algorithm>
#include <stdexcept>

#include "spa/experiment/builtin_envs.hpp"

namespace spa {

namespace {

std::vector<EnvEntry>& entries() {
  static std::vector<EnvEntry> list = [] {
    std::vector<EnvEntry> builtin;
    builtin.push_back(flocking_env_entry());
    builtin.push_back(mpe_spread_env_entry());
    return builtin;
  }();
  return list;
}

std::string name_list() {
  std::string list;
  for (const auto& e : entries()) list += (list.empty() ? "" : " | ") + e.name;
  return list;
}

}  // namespace

std::vector<FieldRow> EnvSections::field_rows() const {
  // what config --print-defaults shows, so that config --fields leaves out no field of the env
  Json doc;
  write(doc);
  std::vector<FieldRow> rows;
  for (const auto& section : section_names()) {
    if (!doc.contains(section) || !doc.at(section).is_object()) continue;
    for (const auto& [key, value] : doc.at(section).items())
      rows.push_back({section + "." + key, value.dump(), "", "", "(no help declared by the env)"});
  }
  return rows;
}

void register_env(EnvEntry entry) {
  if (entry.name.empty() || !entry.defaults || !entry.episode_spec)
    throw std::invalid_argument("register_env: an entry needs a name, defaults and an episode spec");
  for (const auto& e : entries())
    if (e.name == entry.name)
      throw std::invalid_argument("register_env: an env called '" + entry.name + "' is registered already");
  for (const auto& p : entry.priors)
    if (std::find(entry.policies.begin(), entry.policies.end(), p) == entry.policies.end())
      throw std::invalid_argument("register_env: env " + entry.name + "'s prior '" + p +
                                  "' is not one of its policies");
  entries().push_back(std::move(entry));
}

const std::vector<EnvEntry>& env_entries() { return entries(); }

const EnvEntry& env_entry(const std::string& name) {
  for (const auto& e : entries())
    if (e.name == name) return e;
  throw std::invalid_argument("invalid --env = " + name + ": expected " + name_list());
}

std::vector<std::string> env_names() {
  std::vector<std::string> names;
  for (const auto& e : entries()) names.push_back(e.name);
  return names;
}

std::string reference_label(const EnvEntry& entry) {
  return entry.reference_label.empty() ? entry.priors.front() + " policy" : entry.reference_label;
}

std::string success_metric_name(const EpisodeSpec& spec) {
  for (const auto& m : spec.metrics)
    if (m.of == MetricSpec::Of::kOutcomeRate && m.index == spec.success_outcome) return m.name;
  return spec.metrics.front().name;
}

std::string return_metric_name(const EpisodeSpec& spec) {
  for (const auto& m : spec.metrics)
    if (m.of == MetricSpec::Of::kReturn) return m.name;
  return spec.metrics.at(spec.metrics.size() > 1 ? 1 : 0).name;
}

std::string action_mapping(const EnvEntry& entry, const EnvSections& env) {
  if (entry.action_mapping) return entry.action_mapping(env);
  return "actions in [-1, 1]^act_dim as the " + entry.name + " env reads them (no description registered)";
}

std::string choice_list(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t k = 0; k < names.size(); ++k)
    list += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
  return list;
}

}  // namespace spa
