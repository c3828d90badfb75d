// The learner's checkpoint records: every network as named tensors (checkpoint_file.hpp), its
// optimiser's moments named like it, and matd3's delay state.

#include <algorithm>
#include <tuple>

#include "spa/learn/learner.hpp"

namespace spa {

std::vector<std::tuple<std::string, nn::Network*, Optimizer*>> Learner::named_networks() {
  std::vector<std::tuple<std::string, nn::Network*, Optimizer*>> nets = {
      {"learner.actor", actor_.get(), actor_adam_.get()}, {"learner.target_actor", target_actor_.get(), nullptr}};
  for (std::size_t k = 0; k < critics_.size(); ++k) {
    const std::string critic = k == 0 ? "critic" : "critic" + std::to_string(k + 1);
    nets.emplace_back("learner." + critic, critics_[k].net.get(), critics_[k].adam.get());
    nets.emplace_back("learner.target_" + critic, critics_[k].target.get(), nullptr);
  }
  return nets;
}

void Learner::save(CheckpointWriter& out) const {
  for (auto& [name, net, adam] : const_cast<Learner*>(this)->named_networks())
    adam ? save_network(out, name, net->params(), *adam)
         : save_tensors(out, name, net->params(), net->params().values());
  if (!twin_critics()) return;
  out.put("learner.updates", &updates_, sizeof(updates_));
  const UpdateStats& l = last_actor_stats_;
  const double last[] = {l.actor_loss, l.alpha, l.clone_fraction, l.q_mean, l.q_mu_mean, l.actor_grad_norm};
  out.put("learner.last_actor_stats", last, sizeof(last));
}

void Learner::load(const CheckpointReader& in) {
  for (auto& [name, net, adam] : named_networks())
    adam ? load_network(in, name, net->params(), *adam)
         : load_tensors(in, name, net->params(), net->params().values());
  if (!twin_critics()) return;
  in.get("learner.updates", &updates_, sizeof(updates_));
  double last[6];
  in.get("learner.last_actor_stats", last, sizeof(last));
  UpdateStats& l = last_actor_stats_;
  std::tie(l.actor_loss, l.alpha, l.clone_fraction, l.q_mean, l.q_mu_mean, l.actor_grad_norm) =
      std::tie(last[0], last[1], last[2], last[3], last[4], last[5]);
}

void Learner::load_weights(const CheckpointReader& in) {
  // every network first checked, then read: a mismatch leaves this learner as it was
  std::vector<std::vector<float>> values;
  for (auto& [name, net, adam] : named_networks()) {
    values.emplace_back(net->params().values(), net->params().values() + net->params().size());
    load_tensors(in, name, net->params(), values.back().data());
  }
  std::size_t k = 0;
  for (auto& [name, net, adam] : named_networks())
    std::copy(values[k].begin(), values[k].end(), net->params().values()), ++k;
}

}  // namespace spa
