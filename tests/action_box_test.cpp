#include <catch2/catch.hpp>

#include "spa/learn/action_box.hpp"

TEST_CASE("action box: the angle wraps modulo 2 into [-1, 1), other components clip",
          "[action_box]") {
  CHECK(spa::wrap_unit(0.25) == 0.25);
  CHECK(spa::wrap_unit(1.0) == -1.0);   // +pi is -pi
  CHECK(spa::wrap_unit(1.5) == -0.5);
  CHECK(spa::wrap_unit(-1.25) == 0.75);
  CHECK(spa::to_box(1.5, true) == -0.5);
  CHECK(spa::to_box(1.5, false) == 1.0);
  CHECK(spa::to_box(-3.0, false) == -1.0);
  // the cloning distance of the angle goes the short way round
  CHECK(spa::box_difference(0.9, -0.9, true) == Approx(-0.2));
  CHECK(spa::box_difference(0.9, -0.9, false) == Approx(1.8));
}

TEST_CASE("action box: the Ornstein-Uhlenbeck step, by hand", "[action_box]") {
  double x = 0.0;
  // theta 0.15: x1 = 0 + 0.1; x2 = 0.1 - 0.015 - 0.2 = -0.115; x3 = -0.115 + 0.01725 + 0 = -0.09775
  CHECK(spa::ou_step(x, 0.15, 0.1) == Approx(0.1));
  CHECK(spa::ou_step(x, 0.15, -0.2) == Approx(-0.115));
  CHECK(spa::ou_step(x, 0.15, 0.0) == Approx(-0.09775));
  CHECK(x == Approx(-0.09775));
  // theta 1: no memory, the noise is the increment itself
  CHECK(spa::ou_step(x, 1.0, 0.3) == Approx(0.3));
}
