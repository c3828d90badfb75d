// The actors as a PyTorch state dict (torch_backend.hpp): the one use of LibTorch's pickler.

#include <torch/serialize.h>

#include "spa/core/config_io.hpp"
#include "spa/learn_torch/torch_backend.hpp"

namespace spa {

void export_actor_torch(const ActorWeights& w, const std::filesystem::path& out) {
  const std::vector<std::int64_t> widths = checked_actor_widths(w, "export_actor_torch");

  // nn::Mlp's flat layout, layer by layer: weights [n, in, out] (used as x @ W), then biases
  // [n, out]; nn.Linear keeps W^T [out, in]. Each tensor is cloned into its own storage, since
  // the pickle writes whole storages.
  float* p = const_cast<float*>(w.params.data());
  c10::Dict<std::string, torch::Tensor> state;
  std::vector<std::vector<std::pair<std::string, torch::Tensor>>> per_agent(w.num_agents);
  std::int64_t offset = 0;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) {
    const std::int64_t in = widths[k], o = widths[k + 1];
    // nn.Sequential numbers Linear k as module 2k (each is followed by its Tanh)
    const std::string linear = "." + std::to_string(2 * k) + ".";
    for (int a = 0; a < w.num_agents; ++a)
      per_agent[a].emplace_back(linear + "weight", torch::from_blob(p + offset + a * in * o, {in, o})
                                                       .t()
                                                       .clone(at::MemoryFormat::Contiguous));
    offset += w.num_agents * in * o;
    for (int a = 0; a < w.num_agents; ++a)
      per_agent[a].emplace_back(linear + "bias", torch::from_blob(p + offset + a * o, {o}).clone());
    offset += w.num_agents * o;
  }
  // the order of Module.state_dict(): agent by agent, then layer by layer
  for (int a = 0; a < w.num_agents; ++a)
    for (auto& [suffix, t] : per_agent[a]) state.insert("agents." + std::to_string(a) + suffix, t);

  c10::impl::GenericList hidden(c10::AnyType::get());
  for (int h : w.hidden) hidden.push_back(static_cast<std::int64_t>(h));
  c10::impl::GenericDict doc(c10::StringType::get(), c10::AnyType::get());
  doc.insert(std::string("format"), std::string(kActorExportFormat));
  doc.insert(std::string("num_agents"), static_cast<std::int64_t>(w.num_agents));
  doc.insert(std::string("obs_dim"), static_cast<std::int64_t>(w.obs_dim));
  doc.insert(std::string("act_dim"), static_cast<std::int64_t>(w.act_dim));
  doc.insert(std::string("hidden"), hidden);
  doc.insert(std::string("shared"), w.shared);
  doc.insert(std::string("state_dict"), state);
  const std::vector<char> bytes = torch::pickle_save(doc);
  write_file_atomic(out, std::string_view(bytes.data(), bytes.size()));
}

}  // namespace spa
