#include "spa/apf/apf_config.hpp"

#include "spa/core/config_fields.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace spa {

namespace {

bool at_least_1e6(double x) { return std::isfinite(x) && x >= 1e-6; }

}  // namespace

// every field once: its key, unit, help and own check (config_fields.hpp)
template <>
struct FieldList<ApfConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"arrival_distance", "units", "d_arr: the navigation force saturates beyond it; auto: env.arrival_distance (n)",
                kPositive},
          c.arrival_distance);
    visit(Field{"beta_nav", "", "beta_nav; auto: 1 / apf.arrival_distance (the paper's)", kNonNegative}, c.beta_nav);
    visit(Field{"flock_safe_distance", "units", "d_fs", kPositive}, c.flock_safe_distance);
    visit(Field{"beta_flock", "", "beta_flock (the paper: 0.1 / d_fs)", kNonNegative}, c.beta_flock);
    visit(Field{"collision_safe_distance", "units", "d_col", kPositive}, c.collision_safe_distance);
    visit(Field{"beta_col", "", "beta_col", kNonNegative}, c.beta_col);
    // the per-ray bound 1 - delta_k >= 0 depends on the env's ray angles: ApfPolicy checks it
    visit(Field{"collision_delta_per_30deg", "", "delta_k = this * (ray angle from heading) / 30 deg", kNonNegative},
          c.collision_delta_per_30deg);
    visit(Field{"crossing_safe_distance", "units", "d_cross", kPositive}, c.crossing_safe_distance);
    visit(Field{"beta_cross", "", "beta_cross", kNonNegative}, c.beta_cross);
    visit(Field{"force_scale", "units/step^2", "acceleration per APF force unit", kPositive}, c.force_scale);
    // below 1e-6 units the capped 1/d^3 of seven rays could overflow to inf
    visit(Field{"repulsion_min_distance", "units",
                "the collision and crossing forces take a distance below this as this (a reading 0 gives a huge but "
                "finite force); not in the paper",
                {at_least_1e6, "a finite number >= 1e-6"}},
          c.repulsion_min_distance);
  }
};

void ApfConfig::validate() const {
  check_fields(*this, "apf");
  // at or above a safe distance the capped repulsion 1/d - 1/d_safe would turn attractive
  const double min_safe = std::min(collision_safe_distance, crossing_safe_distance);
  require(repulsion_min_distance < min_safe, "apf.repulsion_min_distance", repulsion_min_distance,
          "a number < min(apf.collision_safe_distance, apf.crossing_safe_distance) = " +
              std::to_string(min_safe));
}

std::vector<FieldRow> ApfConfig::fields() const { return field_rows(*this, "apf"); }

ApfConfig ApfConfig::resolved(double env_arrival_distance) const {
  ApfConfig c = *this;
  c.arrival_distance = arrival_distance.value_or(env_arrival_distance);
  c.beta_nav = beta_nav.value_or(1.0 / *c.arrival_distance);
  return c;
}

void to_json(Json& j, const ApfConfig& c) { write_fields(c, j); }

void from_json(const Json& j, ApfConfig& c) { read_fields(j, c, "apf"); }

}  // namespace spa
