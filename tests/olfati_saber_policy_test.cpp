// Olfati-Saber's flocking algorithm on hand-built observations (default env and config:
// eps 0.1, a = b = 5, h_alpha 0.2, h_beta 0.9, d = 1.2, r = 1.44, d' = 1 units). The expected
// numbers were worked out from the paper's formulas with a calculator, not from this code.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "spa/olfati_saber/olfati_saber_policy.hpp"

using spa::FlockingConfig;
using spa::OlfatiSaberConfig;
using spa::OlfatiSaberPolicy;
namespace os = spa::olfati_saber;

namespace {

// others far away (beyond r), nothing seen, velocity (0.2, 0), target at (tx, ty) units
std::vector<double> observation(double tx, double ty) {
  std::vector<double> o(15, 1.0);
  o[0] = tx / 36;
  o[1] = ty / 36;
  o[2] = 10.0 / 36;
  o[3] = 10.0 / 36;
  o[4] = -10.0 / 36;
  o[5] = 10.0 / 36;
  o[13] = 0.2 / 0.5;
  o[14] = 0.0;
  return o;
}

}  // namespace

TEST_CASE("olfati-saber: sigma-norm, bump and sigma_1", "[olfati_saber]") {
  CHECK(os::sigma_norm(2.0, 0.1) == Approx((std::sqrt(1.4) - 1.0) / 0.1));
  CHECK(os::sigma_norm(0.0, 0.1) == 0.0);
  CHECK(os::bump(0.1, 0.2) == 1.0);
  CHECK(os::bump(0.6, 0.2) == Approx(0.5));  // (1 + cos(pi / 2)) / 2
  CHECK(os::bump(1.0, 0.2) == Approx(0.0).margin(1e-15));
  CHECK(os::bump(1.2, 0.2) == 0.0);
  CHECK(os::bump(-0.1, 0.2) == 0.0);
  CHECK(os::sigma_1(1.0) == Approx(1.0 / std::sqrt(2.0)));
}

TEST_CASE("olfati-saber: the lattice and obstacle actions vanish at their distances", "[olfati_saber]") {
  const OlfatiSaberPolicy p(OlfatiSaberConfig{}, FlockingConfig{});
  CHECK(p.phi_alpha(os::sigma_norm(1.2, 0.1)) == Approx(0.0).margin(1e-12));  // at d: no force
  CHECK(p.phi_alpha(os::sigma_norm(1.0, 0.1)) < 0.0);   // closer: repulsion
  CHECK(p.phi_alpha(os::sigma_norm(1.3, 0.1)) > 0.0);   // farther, within r: attraction
  CHECK(p.phi_alpha(os::sigma_norm(1.5, 0.1)) == 0.0);  // beyond r = 1.44
  CHECK(p.phi_beta(os::sigma_norm(1.0, 0.1)) == Approx(0.0).margin(1e-12));
  CHECK(p.phi_beta(os::sigma_norm(0.5, 0.1)) < 0.0);
}

TEST_CASE("olfati-saber: gamma alone, by hand, and its clipped action", "[olfati_saber]") {
  FlockingConfig cartesian;
  cartesian.action_mode = spa::ActionMode::kCartesian;
  const OlfatiSaberPolicy p(OlfatiSaberConfig{}, cartesian);
  const auto obs = observation(3.0, 4.0);
  const spa::OlfatiSaberForces f = p.forces(obs.data());
  CHECK(f.alpha.norm() == 0.0);
  CHECK(f.beta.norm() == 0.0);
  // c1 (3, 4) / sqrt(1 + 25) - c2 (0.2, 0)
  CHECK(f.gamma.x() == Approx(0.48834840541455216));
  CHECK(f.gamma.y() == Approx(0.7844645405527362));
  double action[2];
  p.act_one(obs.data(), action);  // |F| = 0.924 > F_max = 0.5: clipped onto the disc
  CHECK(action[0] == Approx(0.5284868755300426));
  CHECK(action[1] == Approx(0.8489414717119746));
  // the default polar_vector action: the magnitude clipped to 1, the same direction
  const OlfatiSaberPolicy polar_vector(OlfatiSaberConfig{}, FlockingConfig{});
  double pv[3];
  polar_vector.act_one(obs.data(), pv);
  CHECK(pv[0] == 1.0);
  CHECK(pv[1] == Approx(0.5284868755300426));
  CHECK(pv[2] == Approx(0.8489414717119746));
}

TEST_CASE("olfati-saber: one neighbour and one obstacle, by hand", "[olfati_saber]") {
  const OlfatiSaberPolicy p(OlfatiSaberConfig{}, FlockingConfig{});
  auto obs = observation(0.0, 0.0);
  obs[0] = obs[1] = 0.0;    // on the target: no gamma pull, only the damping -0.5 v
  obs[2] = 1.0 / 36;        // a neighbour 1 unit along +x, inside d = 1.2
  obs[3] = 0.0;
  spa::OlfatiSaberForces f = p.forces(obs.data());
  CHECK(f.alpha.x() == Approx(-0.1361445955804903));
  CHECK(f.alpha.y() == Approx(0.0).margin(1e-15));
  CHECK(f.gamma.x() == Approx(-0.1));
  // the centre ray (the heading, +x) hits at 0.1 * 4 + 0.2 = 0.6 units: the gradient term and
  // the velocity term (own velocity onto the surface, normal = ray: 0, minus p)
  obs[2] = 10.0 / 36;
  obs[3] = 10.0 / 36;
  obs[9] = 0.1;
  f = p.forces(obs.data());
  CHECK(f.alpha.norm() == 0.0);
  CHECK(f.beta.x() == Approx(-0.8638639251285601));
  CHECK(f.beta.y() == Approx(0.0).margin(1e-12));
}

TEST_CASE("olfati-saber: config validation and JSON round trip", "[olfati_saber]") {
  OlfatiSaberConfig c;
  c.b = 4.0;
  REQUIRE_THROWS_WITH(c.validate(), Catch::Contains("olfati_saber.b = 4"));
  c = OlfatiSaberConfig{};
  c.h_alpha = 1.0;
  REQUIRE_THROWS_WITH(c.validate(), Catch::Contains("olfati_saber.h_alpha"));
  c = OlfatiSaberConfig{};
  c.range_ratio = 1.0;
  REQUIRE_THROWS_WITH(c.validate(), Catch::Contains("olfati_saber.range_ratio"));
  c = OlfatiSaberConfig{};
  c.c1_gamma = 2.5;
  spa::Json j;
  to_json(j, c);
  OlfatiSaberConfig back;
  from_json(j, back);
  CHECK(back.c1_gamma == 2.5);
  j["c3"] = 1.0;
  REQUIRE_THROWS_WITH(from_json(j, back), Catch::Contains("c3"));
}
