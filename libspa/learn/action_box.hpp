#pragma once
// Arithmetic in the normalised action box [-1, 1]^act_dim (SPEC 2): the angle component u1 is
// periodic (u1 = phi / pi), every other component is clipped.

#include <cmath>

namespace spa {

/// x wrapped modulo 2 into [-1, 1): the angle difference in u1 units (modulo 2 pi in phi).
inline double wrap_unit(double x) { return x - 2.0 * std::floor((x + 1.0) * 0.5); }

/// An exploratory action component: the periodic one wraps, the others are clipped to [-1, 1].
inline double to_box(double u, bool periodic) {
  if (periodic) return wrap_unit(u);
  return u < -1.0 ? -1.0 : (u > 1.0 ? 1.0 : u);
}

/// One step of the Ornstein-Uhlenbeck exploration process (learner.noise_type = ou), discretised
/// with dt = 1 env step as DDPG does: x <- x + theta (0 - x) + increment, where increment is the
/// step's N(0, sigma^2) draw. Returns the new x, which is the noise added to the action.
inline double ou_step(double& x, double theta, double increment) {
  x += -theta * x + increment;
  return x;
}

/// The difference of two actions' component, as the cloning distance takes it: wrapped for the
/// periodic component. Its derivative with respect to `a` is 1 (almost everywhere).
inline double box_difference(double a, double b, bool periodic) {
  return periodic ? wrap_unit(a - b) : a - b;
}

}  // namespace spa
