// Property-based fuzzing: random JSON documents into every config parser, random actions (huge,
// NaN, infinite, denormal) into FlockingEnv::step. The properties: no crash, no undefined
// behaviour (run under ASan/UBSan in CI), only std::invalid_argument for bad input, and finite
// outputs for every accepted step.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "spa/apf/apf_config.hpp"
#include "spa/apf/apf_policy.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/core/rng.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/flocking/flocking_env.hpp"
#ifdef SPA_HAVE_LEARN
#include "spa/learn/learn_config.hpp"
#endif

using spa::Json;
using spa::Rng;

namespace {

// a number from a mix that reaches the edges of every range check
double nasty_double(Rng& rng) {
  static const double specials[] = {0.0,
                                    -0.0,
                                    1.0,
                                    -1.0,
                                    0.5,
                                    1e-300,
                                    std::numeric_limits<double>::denorm_min(),
                                    -std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::lowest(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::quiet_NaN(),
                                    1e308,
                                    3.0,
                                    1e6};
  if (rng.below(2) == 0) return specials[rng.below(std::size(specials))];
  return rng.uniform(-1e3, 1e3);
}

Json random_value(Rng& rng, int depth) {
  switch (rng.below(depth > 2 ? 6 : 8)) {
    case 0: return nasty_double(rng);
    case 1: return static_cast<std::int64_t>(rng.next_u64());  // huge and negative integers
    case 2: return static_cast<int>(rng.below(200)) - 100;
    case 3: return rng.below(2) == 0;
    case 4: return std::string(rng.below(4), static_cast<char>('a' + rng.below(26)));
    case 5: return nullptr;
    case 6: {
      Json a = Json::array();
      for (std::uint64_t k = rng.below(4); k > 0; --k) a.push_back(random_value(rng, depth + 1));
      return a;
    }
    default: {
      Json o = Json::object();
      for (std::uint64_t k = rng.below(4); k > 0; --k)
        o[std::string(1, static_cast<char>('a' + rng.below(26)))] = random_value(rng, depth + 1);
      return o;
    }
  }
}

// mutates a valid document: some fields get random values, sometimes an unknown key appears
Json mutate(const Json& valid, Rng& rng) {
  Json doc = valid;
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (rng.below(4) == 0) *it = random_value(rng, 1);
  if (rng.below(8) == 0) doc["zz_unknown"] = 1;
  if (rng.below(16) == 0) doc = random_value(rng, 0);
  return doc;
}

// parses and validates; returns false for a clean rejection, fails the test for anything else
template <class Config>
bool parse(const Json& doc) {
  Config c;
  try {
    from_json(doc, c);
    c.validate();
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

template <class Config>
void fuzz_config(std::uint64_t seed, int inputs, int& accepted) {
  Rng rng(seed);
  Json valid;
  to_json(valid, Config{});
  REQUIRE(parse<Config>(valid));
  for (int i = 0; i < inputs; ++i) accepted += parse<Config>(mutate(valid, rng));
}

}  // namespace

TEST_CASE("config parsers reject random JSON cleanly") {
  const int inputs = 4000;
  int accepted = 0;
  fuzz_config<spa::FlockingConfig>(1, inputs, accepted);
  fuzz_config<spa::ApfConfig>(2, inputs, accepted);
  fuzz_config<spa::EvalConfig>(3, inputs, accepted);
#ifdef SPA_HAVE_LEARN
  fuzz_config<spa::LearnerConfig>(4, inputs, accepted);
  fuzz_config<spa::TrainConfig>(5, inputs, accepted);
#endif
  // some mutations keep a valid config (e.g. a field set to 3 or 1e6); most do not
  CHECK(accepted > 0);
}

TEST_CASE("accepted env configs build an env that resets and steps") {
  Rng rng(11);
  Json valid;
  to_json(valid, spa::FlockingConfig{});
  int built = 0;
  for (int i = 0; i < 400 && built < 40; ++i) {
    // only numeric perturbations within a factor of two, so that most configs are feasible
    Json doc = valid;
    for (auto it = doc.begin(); it != doc.end(); ++it)
      if (it->is_number_float() && rng.below(3) == 0) *it = it->get<double>() * rng.uniform(0.5, 2.0);
    spa::FlockingConfig cfg;
    try {
      from_json(doc, cfg);
      cfg.validate();
    } catch (const std::invalid_argument&) {
      continue;
    }
    try {
      spa::FlockingEnv env(cfg);
      const auto& obs = env.reset(rng.next_u64() >> 2);
      REQUIRE(obs.allFinite());
      spa::AgentArray a = spa::AgentArray::Zero(cfg.num_agents, cfg.action_dim());
      for (int t = 0; t < 5; ++t) {
        const auto& r = env.step(a);
        REQUIRE(r.observations.allFinite());
        REQUIRE(r.rewards.allFinite());
        if (r.terminated || r.truncated) break;
      }
      ++built;
    } catch (const std::runtime_error&) {
      // an infeasible layout (obstacles that cannot be placed) is reported, not looped on
    }
  }
  CHECK(built > 0);
}

TEST_CASE("FlockingEnv::step survives hostile actions") {
  spa::FlockingConfig cfg;
  spa::FlockingEnv env(cfg);
  Rng rng(99);
  int steps = 0, rejected = 0, episodes = 0;
  spa::AgentArray a(cfg.num_agents, cfg.action_dim());
  const int total = 100000;
  env.reset(0);
  ++episodes;
  for (int i = 0; i < total; ++i) {
    bool finite = true;
    for (int k = 0; k < a.size(); ++k) {
      a.data()[k] = nasty_double(rng);
      finite = finite && std::isfinite(a.data()[k]);
    }
    if (!finite) {
      CHECK_THROWS_AS(env.step(a), std::invalid_argument);
      ++rejected;
      continue;
    }
    const auto& r = env.step(a);
    ++steps;
    REQUIRE(r.observations.allFinite());
    // normalised slices; a colliding agent may end a little beyond a wall on its last step
    REQUIRE((r.observations.abs() <= 1.05).all());
    REQUIRE(r.rewards.allFinite());
    REQUIRE(r.reward_terms.allFinite());
    if (r.terminated || r.truncated) {
      env.reset(static_cast<std::uint64_t>(++episodes));
    }
  }
  CHECK(rejected > 0);
  CHECK(steps > 0);
  // a wrong shape is rejected too
  CHECK_THROWS_AS(env.step(spa::AgentArray::Zero(cfg.num_agents + 1, cfg.action_dim())), std::invalid_argument);
  CHECK_THROWS_AS(env.step(spa::AgentArray::Zero(cfg.num_agents, cfg.action_dim() - 1)), std::invalid_argument);
}

TEST_CASE("the APF policy gives finite actions on random observations") {
  spa::FlockingConfig env_cfg;
  spa::ApfPolicy apf(spa::ApfConfig{}, env_cfg);
  Rng rng(5);
  spa::AgentArray obs(env_cfg.num_agents, env_cfg.observation_dim()), act;
  for (int i = 0; i < 50000; ++i) {
    for (int k = 0; k < obs.size(); ++k)
      obs.data()[k] = rng.below(8) == 0 ? 0.0 : rng.uniform(-1.0, 1.0);
    apf.act(obs, act);
    REQUIRE(act.allFinite());
    REQUIRE((act.abs() <= 1.0).all());
  }
}
