#include <catch2/catch.hpp>

#include <cstring>
#include <set>

#include "spa/learn/replay_buffer.hpp"

namespace {

void add_step(spa::ReplayBuffer& b, double value, bool term, bool trunc) {
  const int n = b.num_agents();
  spa::AgentArray obs = spa::AgentArray::Constant(n, 3, value);
  spa::AgentArray act = spa::AgentArray::Constant(n, 2, -value);
  Eigen::ArrayXd rew = Eigen::ArrayXd::Constant(n, value * 10);
  b.add(obs, act, rew, obs + 1, act * 0.5, act * 0.25, term, trunc);
}

}  // namespace

TEST_CASE("replay buffer: rows are contiguous, agents in a row", "[replay_buffer]") {
  spa::ReplayBuffer b(4, 2, 3, 2);
  spa::AgentArray obs(2, 3);
  obs << 1, 2, 3, 4, 5, 6;
  spa::AgentArray act(2, 2);
  act << 0.1, 0.2, 0.3, 0.4;
  Eigen::ArrayXd rew(2);
  rew << -1, -2;
  b.add(obs, act, rew, obs * 2, act * 3, act * 4, true, false);
  REQUIRE(b.size() == 1);
  for (int k = 0; k < 6; ++k) {
    CHECK(b.obs(0)[k] == Approx(k + 1));
    CHECK(b.next_obs(0)[k] == Approx(2 * (k + 1)));
  }
  CHECK(b.actions(0)[3] == Approx(0.4));
  CHECK(b.mu_action(0)[1] == Approx(0.6));
  CHECK(b.mu_next_action(0)[2] == Approx(1.2));
  CHECK(b.rewards(0)[1] == Approx(-2));
  CHECK(b.terminated(0));
  CHECK_FALSE(b.truncated(0));
}

TEST_CASE("replay buffer: terminated and truncated are stored apart; the ring overwrites",
          "[replay_buffer]") {
  spa::ReplayBuffer b(3, 2, 3, 2);
  add_step(b, 1, false, true);
  add_step(b, 2, true, false);
  add_step(b, 3, false, false);
  add_step(b, 4, false, true);  // overwrites row 0
  CHECK(b.size() == 3);
  CHECK(b.next_index() == 1);
  CHECK(b.obs(0)[0] == Approx(4));
  CHECK(b.truncated(0));
  CHECK_FALSE(b.terminated(0));
  CHECK(b.terminated(1));
  CHECK_FALSE(b.truncated(1));
  CHECK_THROWS_AS(b.add(spa::AgentArray::Zero(3, 3), spa::AgentArray::Zero(2, 2),
                        Eigen::ArrayXd::Zero(2), spa::AgentArray::Zero(2, 3),
                        spa::AgentArray::Zero(2, 2), spa::AgentArray::Zero(2, 2), false, false),
                  std::invalid_argument);
}

TEST_CASE("replay buffer: each agent samples its own, uniform mini-batch", "[replay_buffer]") {
  spa::ReplayBuffer b(1000, 3, 3, 2);
  for (int k = 0; k < 1000; ++k) add_step(b, k, false, false);
  spa::Rng rng(7);
  std::vector<std::int64_t> idx;
  std::vector<int> counts(10, 0);
  int same = 0;
  for (int rep = 0; rep < 200; ++rep) {
    b.sample_indices(rng, 32, idx);
    REQUIRE(idx.size() == 96);
    std::set<std::int64_t> a0(idx.begin(), idx.begin() + 32), a1(idx.begin() + 32, idx.begin() + 64);
    same += a0 == a1;
    for (auto t : idx) {
      REQUIRE((t >= 0 && t < 1000));
      ++counts[t / 100];
    }
  }
  CHECK(same == 0);
  for (int c : counts) CHECK(std::abs(c - 1920) < 250);  // 19200 draws over 10 bins
}

TEST_CASE("replay buffer: o' is kept once and read back exactly", "[replay_buffer]") {
  // capacity 4, 1 agent, obs_dim 2; an episode 1 -> 2 -> 3 (truncated), then a jump to 10 -> 11
  // that the next row does not continue (9 != 11), then 9 -> 8 (terminated)
  spa::ReplayBuffer b(4, 1, 2, 1);
  auto o = [](double v) { return spa::AgentArray::Constant(1, 2, v); };
  const spa::AgentArray a = spa::AgentArray::Zero(1, 1);
  const Eigen::ArrayXd r = Eigen::ArrayXd::Zero(1);
  b.add(o(1), a, r, o(2), a, a, false, false);
  CHECK(b.next_obs(0)[0] == 2.0f);  // newest row: its o' is pending
  b.add(o(2), a, r, o(3), a, a, false, true);
  CHECK(b.next_obs(0)[1] == 2.0f);  // continued: read from row 1's o
  CHECK(b.next_obs(1)[0] == 3.0f);  // episode end: its own copy
  b.add(o(10), a, r, o(11), a, a, false, false);
  b.add(o(9), a, r, o(8), a, a, true, false);
  CHECK(b.next_obs(2)[0] == 11.0f);  // not continued by row 3 (o = 9): kept
  CHECK(b.next_obs(3)[0] == 8.0f);
  // the ring overwrites row 0 with a new episode; the others read as before
  b.add(o(20), a, r, o(21), a, a, false, false);
  CHECK(b.obs(0)[0] == 20.0f);
  CHECK(b.next_obs(0)[0] == 21.0f);
  CHECK(b.next_obs(1)[0] == 3.0f);
  CHECK(b.next_obs(2)[0] == 11.0f);
  CHECK(b.next_obs(3)[0] == 8.0f);
  // row 0 continued into row 1 across the ring's end
  b.add(o(21), a, r, o(22), a, a, false, false);
  CHECK(b.next_obs(0)[0] == 21.0f);
  CHECK(b.next_obs(1)[0] == 22.0f);
}

TEST_CASE("replay buffer: the queue of episode ends holds the stored rows' ends only",
          "[replay_buffer]") {
  // 1 agent, obs_dim 1; every episode lasts 3 steps; the ring wraps many times
  const std::int64_t capacity = 30;
  spa::ReplayBuffer b(capacity, 1, 1, 1);
  const spa::AgentArray a = spa::AgentArray::Zero(1, 1);
  const Eigen::ArrayXd r = Eigen::ArrayXd::Zero(1);
  double v = 0;
  for (int episode = 0; episode < 4000; ++episode) {
    for (int step = 0; step < 3; ++step) {
      const bool end = step == 2;
      b.add(spa::AgentArray::Constant(1, 1, v), a, r, spa::AgentArray::Constant(1, 1, v + 0.5), a,
            a, end, false);
      v += end ? 10.0 : 0.5;
    }
    // one end per 3 rows among the stored rows, never more
    REQUIRE(b.end_rows() <= capacity / 3 + 1);
  }
  CHECK(b.end_rows() == capacity / 3);
  // its initial slots hold them: it does not grow with the 4000 episodes played
  CHECK(b.end_slots() == 256);
  for (std::int64_t t = 0; t < capacity; ++t) REQUIRE(b.next_obs(t)[0] == b.obs(t)[0] + 0.5f);

  // 1-step episodes: every row ends one, and the queue grows to hold them all
  spa::ReplayBuffer one(1000, 1, 1, 1);
  for (int k = 0; k < 5000; ++k)
    one.add(spa::AgentArray::Constant(1, 1, k), a, r, spa::AgentArray::Constant(1, 1, -k), a, a,
            true, false);
  CHECK(one.end_rows() == 1000);
  CHECK(one.end_slots() == 1024);
  for (std::int64_t t = 0; t < one.size(); ++t) REQUIRE(one.next_obs(t)[0] == -one.obs(t)[0]);
}

TEST_CASE("replay buffer: fields and layout restore an identical buffer", "[replay_buffer]") {
  spa::ReplayBuffer a(50, 2, 3, 2), b(50, 2, 3, 2);
  spa::Rng rng(4);
  double v = 0;
  for (int k = 0; k < 130; ++k) {  // wraps the ring twice
    const bool end = rng.uniform() < 0.2;
    add_step(a, v, end, false);
    v = end ? v + 100 : v + 1;  // a new episode starts elsewhere
  }
  b.restore_layout(a.layout());
  auto fa = a.fields(), fb = b.fields();
  REQUIRE(fa.size() == fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    REQUIRE(fa[k].bytes == fb[k].bytes);
    std::memcpy(fb[k].data, fa[k].data, fa[k].bytes);
  }
  for (std::int64_t t = 0; t < a.size(); ++t)
    for (int k = 0; k < 6; ++k) REQUIRE(a.next_obs(t)[k] == b.next_obs(t)[k]);
  // both go on identically
  add_step(a, v, false, false);
  add_step(b, v, false, false);
  for (std::int64_t t = 0; t < a.size(); ++t) REQUIRE(a.next_obs(t)[0] == b.next_obs(t)[0]);
  CHECK_THROWS_AS(b.restore_layout({1, 2, 3}), std::invalid_argument);
  CHECK_THROWS_AS(b.restore_layout({10, 3, 0, 0, -1}), std::invalid_argument);  // next != size
}

TEST_CASE("replay buffer: neighbour ids are kept for o and o', checked, and restored", "[replay_buffer]") {
  spa::ReplayBuffer b(4, 3, 3, 2, 2);
  CHECK(b.neighbours() == 2);
  spa::AgentArray obs = spa::AgentArray::Constant(3, 3, 0.5), act = spa::AgentArray::Zero(3, 2);
  Eigen::ArrayXd rew = Eigen::ArrayXd::Zero(3);
  const std::vector<int> ids = {1, 2, 0, 2, 1, -1}, next = {2, 1, 2, 0, 0, 1};
  // without ids, with too few, or with one out of range: refused, nothing stored
  CHECK_THROWS_WITH(b.add(obs, act, rew, obs, act, act, false, false),
                    Catch::Contains("neighbour ids"));
  const std::vector<int> short_ids = {1, 2};
  CHECK_THROWS_AS(b.add(obs, act, rew, obs, act, act, false, false, &short_ids, &next),
                  std::invalid_argument);
  const std::vector<int> bad = {1, 2, 0, 3, 1, -1};
  CHECK_THROWS_WITH(b.add(obs, act, rew, obs, act, act, false, false, &ids, &bad),
                    Catch::Contains("neighbour id 3"));
  CHECK(b.size() == 0);
  b.add(obs, act, rew, obs, act, act, false, true, &ids, &next);
  for (int e = 0; e < 6; ++e) {
    CHECK(b.neighbour_ids(0)[e] == ids[e]);
    CHECK(b.next_neighbour_ids(0)[e] == next[e]);
  }
  // the ids travel with the checkpoint fields
  spa::ReplayBuffer c(4, 3, 3, 2, 2);
  c.restore_layout(b.layout());
  auto fb = b.fields(), fc = c.fields();
  REQUIRE(fb.size() == fc.size());
  CHECK(std::string(fb[fb.size() - 1].name) == "buffer.next_neighbour_ids");
  for (std::size_t k = 0; k < fb.size(); ++k) std::memcpy(fc[k].data, fb[k].data, fb[k].bytes);
  CHECK(c.next_neighbour_ids(0)[4] == 0);
  CHECK(c.neighbour_ids(0)[5] == -1);
  // a buffer without neighbours has no such fields; ids fit a byte: at most 127 agents
  CHECK(spa::ReplayBuffer(4, 3, 3, 2).fields().size() == fb.size() - 2);
  CHECK_THROWS_AS(spa::ReplayBuffer(4, 128, 3, 2, 3), std::invalid_argument);
}
