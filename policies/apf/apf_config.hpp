#pragma once
// The artificial-potential-field controller's parameters (SPEC section 6). Distances in units,
// forces dimensionless ("APF units"), converted to an acceleration by force_scale.

#include <optional>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"

namespace spa {

/// The defaults; each field's unit, check and meaning are declared with it in apf_config.cpp
/// (its FieldList), which JSON, validation and the reference table (docs/config.md) read.
struct ApfConfig {
  std::optional<double> arrival_distance;  // d_arr; auto: env.arrival_distance
  std::optional<double> beta_nav;          // auto: 1 / d_arr
  double flock_safe_distance = 1.0;        // d_fs
  double beta_flock = 0.1;
  double collision_safe_distance = 1.0;    // d_col
  double beta_col = 5.0;
  double collision_delta_per_30deg = 0.2;
  double crossing_safe_distance = 1.0;     // d_cross
  double beta_cross = 5.0;
  double force_scale = 1.0;
  /// the collision and crossing forces take a distance below this as this, so that a reading 0
  /// (touching or inside an obstacle) or coincident agents give a huge but finite force (then
  /// clipped to F_max); in [1e-6, min(d_col, d_cross))
  double repulsion_min_distance = 1e-3;

  /// Throws std::invalid_argument naming the field, its value and what was expected ("auto"
  /// fields are checked once resolved).
  void validate() const;
  /// A copy with every "auto" replaced by its value, for the env's d_arr (units).
  ApfConfig resolved(double env_arrival_distance) const;
  /// The reference table's rows of section "apf" (this config's values as the defaults).
  std::vector<FieldRow> fields() const;
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "apf").
void to_json(Json& j, const ApfConfig& c);
void from_json(const Json& j, ApfConfig& c);

}  // namespace spa
