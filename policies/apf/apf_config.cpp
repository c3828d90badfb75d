#include "apf/apf_config.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace spa {

void ApfConfig::validate() const {
  if (arrival_distance) require_positive(*arrival_distance, "apf.arrival_distance");
  if (beta_nav) require_non_negative(*beta_nav, "apf.beta_nav");
  require_positive(flock_safe_distance, "apf.flock_safe_distance");
  require_non_negative(beta_flock, "apf.beta_flock");
  require_positive(collision_safe_distance, "apf.collision_safe_distance");
  require_non_negative(beta_col, "apf.beta_col");
  // the per-ray bound 1 - delta_k >= 0 depends on the env's ray angles: ApfPolicy checks it
  require_non_negative(collision_delta_per_30deg, "apf.collision_delta_per_30deg");
  require_positive(crossing_safe_distance, "apf.crossing_safe_distance");
  require_non_negative(beta_cross, "apf.beta_cross");
  require_positive(force_scale, "apf.force_scale");
  // below 1e-6 units the capped 1/d^3 of seven rays could overflow to inf
  require(std::isfinite(repulsion_min_distance) && repulsion_min_distance >= 1e-6,
          "apf.repulsion_min_distance", repulsion_min_distance, "a finite number >= 1e-6");
  // at or above a safe distance the capped repulsion 1/d - 1/d_safe would turn attractive
  const double min_safe = std::min(collision_safe_distance, crossing_safe_distance);
  require(repulsion_min_distance < min_safe, "apf.repulsion_min_distance", repulsion_min_distance,
          "a number < min(apf.collision_safe_distance, apf.crossing_safe_distance) = " +
              std::to_string(min_safe));
}

ApfConfig ApfConfig::resolved(double env_arrival_distance) const {
  ApfConfig c = *this;
  c.arrival_distance = arrival_distance.value_or(env_arrival_distance);
  c.beta_nav = beta_nav.value_or(1.0 / *c.arrival_distance);
  return c;
}

void to_json(Json& j, const ApfConfig& c) {
  j = Json{
      {"arrival_distance", auto_json(c.arrival_distance)},
      {"beta_nav", auto_json(c.beta_nav)},
      {"flock_safe_distance", c.flock_safe_distance},
      {"beta_flock", c.beta_flock},
      {"collision_safe_distance", c.collision_safe_distance},
      {"beta_col", c.beta_col},
      {"collision_delta_per_30deg", c.collision_delta_per_30deg},
      {"crossing_safe_distance", c.crossing_safe_distance},
      {"beta_cross", c.beta_cross},
      {"force_scale", c.force_scale},
      {"repulsion_min_distance", c.repulsion_min_distance},
  };
}

void from_json(const Json& j, ApfConfig& c) {
  ConfigReader r(j, "apf");
  r.auto_field("arrival_distance", c.arrival_distance)
      .auto_field("beta_nav", c.beta_nav)
      .field("flock_safe_distance", c.flock_safe_distance)
      .field("beta_flock", c.beta_flock)
      .field("collision_safe_distance", c.collision_safe_distance)
      .field("beta_col", c.beta_col)
      .field("collision_delta_per_30deg", c.collision_delta_per_30deg)
      .field("crossing_safe_distance", c.crossing_safe_distance)
      .field("beta_cross", c.beta_cross)
      .field("force_scale", c.force_scale)
      .field("repulsion_min_distance", c.repulsion_min_distance);
  r.finish();
}

}  // namespace spa
