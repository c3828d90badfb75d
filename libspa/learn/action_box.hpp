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

/// The difference of two actions' component, as the cloning distance takes it: wrapped for the
/// periodic component. Its derivative with respect to `a` is 1 (almost everywhere).
inline double box_difference(double a, double b, bool periodic) {
  return periodic ? wrap_unit(a - b) : a - b;
}

}  // namespace spa
