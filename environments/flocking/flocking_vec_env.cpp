#include "flocking/flocking_vec_env.hpp"

namespace spa {

namespace {

/// VecOutputs as VecEnv's outputs: the info columns by their index in the flocking spec.
template <class T>
VecEnvOutputs<T> generic(const VecOutputs<T>& out) {
  VecEnvOutputs<T> g = out;
  g.info.assign(kNumInfoColumns, nullptr);
  g.info[kInfoForce] = out.force;
  g.info[kInfoFlockDistance] = out.flock_distance;
  return g;
}

}  // namespace

FlockingVecEnv::FlockingVecEnv(const FlockingConfig& config, int num_envs, int threads, AutoresetMode mode)
    : vec_(FlockingEnv(config), num_envs, threads, mode) {}

template <class T>
void FlockingVecEnv::reset(std::uint64_t seed, const VecOutputs<T>& out) {
  vec_.reset(seed, generic(out));
}

template <class T>
void FlockingVecEnv::step(const double* actions, const VecOutputs<T>& out) {
  vec_.step(actions, generic(out));
}

template void FlockingVecEnv::reset<float>(std::uint64_t, const VecOutputs<float>&);
template void FlockingVecEnv::reset<double>(std::uint64_t, const VecOutputs<double>&);
template void FlockingVecEnv::step<float>(const double*, const VecOutputs<float>&);
template void FlockingVecEnv::step<double>(const double*, const VecOutputs<double>&);

}  // namespace spa
