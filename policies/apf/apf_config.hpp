#pragma once
// The artificial-potential-field controller's parameters (SPEC section 6). Distances in units,
// forces dimensionless ("APF units"), converted to an acceleration by force_scale.

#include <optional>

#include "core/config_io.hpp"

namespace spa {

struct ApfConfig {
  /// d_arr, units: the navigation force saturates beyond it; auto: env.arrival_distance (n)
  std::optional<double> arrival_distance;
  std::optional<double> beta_nav;       ///< beta_nav; auto: 1 / apf.arrival_distance (the paper's)
  double flock_safe_distance = 1.0;     ///< d_fs, units
  double beta_flock = 0.1;              ///< beta_flock (the paper: 0.1 / d_fs)
  double collision_safe_distance = 1.0; ///< d_col, units
  double beta_col = 5.0;                ///< beta_col
  double collision_delta_per_30deg = 0.2;  ///< delta_k = this * (ray angle from heading) / 30 deg
  double crossing_safe_distance = 1.0;  ///< d_cross, units
  double beta_cross = 5.0;              ///< beta_cross
  double force_scale = 1.0;             ///< units/step^2 of acceleration per APF force unit
  /// units: the collision and crossing forces take a distance below this as this, so that a
  /// reading 0 (touching or inside an obstacle) or coincident agents give a huge but finite force
  /// (then clipped to F_max). Not in the paper; in [1e-6, min(d_col, d_cross)).
  double repulsion_min_distance = 1e-3;

  /// Throws std::invalid_argument naming the field, its value and what was expected ("auto"
  /// fields are checked once resolved).
  void validate() const;
  /// A copy with every "auto" replaced by its value, for the env's d_arr (units).
  ApfConfig resolved(double env_arrival_distance) const;
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "apf").
void to_json(Json& j, const ApfConfig& c);
void from_json(const Json& j, ApfConfig& c);

}  // namespace spa
