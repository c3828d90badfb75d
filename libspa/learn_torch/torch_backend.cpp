// The torch backend: nn::Network over the torch::nn modules of torch_modules.hpp, differentiated
// by autograd, and Optimizer over torch::optim::Adam.
//
// A network's values and gradients stay in its nn::Parameters: the modules' parameters are views
// of the values, each parameter's .grad() a view of the gradients, and Adam's moments views of
// Optimizer's flat state. So the learner's code between the passes (averaging a shared network's
// gradients, the clipping, the soft target update, the checkpoints) runs unchanged, and the
// backward writes what autograd computes where the native backward writes it.

#include <torch/torch.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "spa/learn/network_backend.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "spa/learn_torch/torch_modules.hpp"
#include "spa/nn/layers.hpp"

namespace spa {

namespace {

struct TorchTape final : nn::Tape {
  torch::Tensor x, pre, out;       // the input (a leaf), the output before and after its tanh
  nn::Tensor3 out_host, pre_host;  // the same, for the learner
  nn::Tensor3 grad_input;
};

TorchTape& torch_tape(nn::Tape& t) {
  auto* tape = dynamic_cast<TorchTape*>(&t);
  if (!tape) throw std::invalid_argument("torch network: the tape is not a torch network's");
  return *tape;
}

void to_host(const torch::Tensor& t, nn::Tensor3& host) {
  const torch::Tensor c = t.contiguous();
  host.resize(c.size(0), c.size(1), c.size(2));
  std::memcpy(host.data.data(), c.data_ptr<float>(), sizeof(float) * static_cast<std::size_t>(host.size()));
}

// the shapes a torch network can be made of (nn::Mlp checks its own): std::invalid_argument
const nn::MlpShape& checked(const nn::MlpShape& s) {
  const nn::SetInput& set = s.set;
  const bool set_ok = set.members == 0 ||
                      (set.members > 0 && set.member_in >= 1 && !set.encoder.empty() && set.presence < set.member_in &&
                       s.in >= set.members * set.member_in &&
                       (set.heads == 0 || (s.in > set.members * set.member_in && set.encoder.back() % set.heads == 0)));
  if (s.groups < 1 || s.in < 1 || s.out < 1 || set.heads < 0 || !set_ok)
    throw std::invalid_argument("torch network: groups, in and out must be >= 1, a set input must fit the row and "
                                "attention heads divide its encoding; got groups " + std::to_string(s.groups) +
                                ", in " + std::to_string(s.in) + ", out " + std::to_string(s.out) + ", set of " +
                                std::to_string(set.members) + " x " + std::to_string(set.member_in) + ", heads " +
                                std::to_string(set.heads));
  return s;
}

class TorchNetwork final : public nn::Network {
 public:
  explicit TorchNetwork(const nn::MlpShape& shape) : shape_(checked(shape)), params_(shape_.groups) {
    // the tensors first (the views are taken once the flat arrays have their final size)
    for (const auto& spec : torch_nn::layer_specs(shape_)) dense_.emplace_back(params_, spec.name, spec.in, spec.out);
    if (shape_.set.members == 0)
      module_ = std::make_shared<torch_nn::MlpNet>(params_, shape_);
    else if (shape_.set.heads == 0)
      module_ = std::make_shared<torch_nn::SetNet>(params_, shape_);
    else
      module_ = std::make_shared<torch_nn::AttentionNet>(params_, shape_);
    for (const auto& item : module_->named_parameters()) {
      torch::Tensor p = item.value();
      p.mutable_grad() = torch_nn::view_of(params_, item.key(), params_.grads());
      parameters_.push_back(p);
    }
  }

  // the modules view this network's own arrays: a copy would share them
  TorchNetwork(const TorchNetwork&) = delete;
  TorchNetwork& operator=(const TorchNetwork&) = delete;

  std::unique_ptr<Network> clone() const override {
    auto copy = std::make_unique<TorchNetwork>(shape_);
    copy->params_.copy_values_from(params_);
    return copy;
  }
  std::unique_ptr<nn::Tape> make_tape() const override { return std::make_unique<TorchTape>(); }

  void reset_parameters(Rng& rng) override {
    // nn::Mlp's draws: group by group, tensor by tensor in registration order
    for (std::int64_t g = 0; g < shape_.groups; ++g)
      for (const nn::Dense& layer : dense_) layer.init_group(params_, g, rng);
  }

  const nn::Tensor3& forward(const nn::Tensor3& x, nn::Tape& t) const override { return run(x, t, true); }
  const nn::Tensor3& evaluate(const nn::Tensor3& x, nn::Tape& t) const override { return run(x, t, false); }

  const nn::Tensor3* backward(nn::Tape& t, const nn::Tensor3& grad_out, bool param_grads, bool input_grad,
                              bool grad_is_pre) override {
    TorchTape& tape = torch_tape(t);
    if (!tape.out.defined() || !tape.out.requires_grad())
      throw std::invalid_argument("torch network: the tape holds no forward pass");
    if (!param_grads && !input_grad) return nullptr;
    const torch::Tensor& y = grad_is_pre ? tape.pre : tape.out;
    const std::int64_t G = y.size(0), R = y.size(1), rows = grad_out.rows;
    if (grad_out.groups != G || rows > R || grad_out.cols != y.size(2))
      throw std::invalid_argument("torch network: backward of [" + std::to_string(grad_out.groups) + ", " +
                                  std::to_string(rows) + ", " + std::to_string(grad_out.cols) +
                                  "] after a forward of [" + std::to_string(G) + ", " + std::to_string(R) + ", " +
                                  std::to_string(y.size(2)) + "]");
    // the rows beyond grad_out's have no loss: a zero gradient
    torch::Tensor g = torch::from_blob(const_cast<float*>(grad_out.data.data()), {grad_out.groups, rows, grad_out.cols});
    if (rows < R) g = torch::cat({g, torch::zeros({G, R - rows, y.size(2)})}, 1);
    std::vector<torch::Tensor> inputs;
    if (param_grads) inputs = parameters_;
    if (input_grad) inputs.push_back(tape.x);
    const auto grads = torch::autograd::grad({y}, inputs, {g}, /*retain_graph=*/false,
                                             /*create_graph=*/false, /*allow_unused=*/true);
    torch::NoGradGuard no_grad;
    if (param_grads)
      for (std::size_t k = 0; k < parameters_.size(); ++k) {
        torch::Tensor dst = parameters_[k].mutable_grad();
        grads[k].defined() ? dst.copy_(grads[k]) : dst.zero_();
      }
    // the graph is spent: a second backward of this forward is refused above
    tape.out = tape.out.detach();
    tape.pre = tape.pre.detach();
    if (!input_grad) return nullptr;
    to_host(grads.back().narrow(1, 0, rows), tape.grad_input);
    return &tape.grad_input;
  }

  const nn::Tensor3& pre_output(const nn::Tape& t) const override {
    return torch_tape(const_cast<nn::Tape&>(t)).pre_host;
  }
  const nn::MlpShape& shape() const override { return shape_; }
  nn::Parameters& params() override { return params_; }
  const nn::Parameters& params() const override { return params_; }

  const std::vector<torch::Tensor>& torch_parameters() const { return parameters_; }

 private:
  // forward (record) or evaluate (no graph)
  const nn::Tensor3& run(const nn::Tensor3& x, nn::Tape& t, bool record) const {
    if ((x.groups != shape_.groups && shape_.groups != 1) || x.cols != shape_.in)
      throw std::invalid_argument("torch network: expected [" +
                                  (shape_.groups == 1 ? std::string("groups") : std::to_string(shape_.groups)) +
                                  ", rows, " + std::to_string(shape_.in) + "], got [" + std::to_string(x.groups) +
                                  ", " + std::to_string(x.rows) + ", " + std::to_string(x.cols) + "]");
    TorchTape& tape = torch_tape(t);
    // without `record`, no graph: the tape then holds no pass a backward can take
    torch::AutoGradMode grad_mode(record);
    tape.x = torch::from_blob(const_cast<float*>(x.data.data()), {x.groups, x.rows, x.cols}).requires_grad_(record);
    tape.pre = module_->forward(tape.x);
    tape.out = shape_.tanh_output ? torch_nn::tanh(tape.pre) : tape.pre;
    to_host(tape.out, tape.out_host);
    if (shape_.tanh_output) to_host(tape.pre, tape.pre_host);
    return tape.out_host;
  }

  nn::MlpShape shape_;
  nn::Parameters params_;
  std::vector<nn::Dense> dense_;
  std::shared_ptr<torch_nn::NetworkModule> module_;
  std::vector<torch::Tensor> parameters_;  // module_->parameters(), views of params_
};

// torch::optim::Adam over a torch network's parameters. It steps them as one tensor: the flat
// array their modules' parameters are views of (and its gradient the flat array their .grad()
// views), since Adam's elementwise update is the same per element either way and a chain of
// tensor operations per layer would cost more than the layers' products on these sizes. Its
// moments are views of Optimizer's m and v, so a checkpoint reads and writes them as FlatAdam's.
class TorchAdam final : public Optimizer {
 public:
  TorchAdam(TorchNetwork& net, const AdamOptions& o)
      : Optimizer(net.params().size(), o),
        flat_(torch::from_blob(net.params().values(), {net.params().size()}).requires_grad_(true)),
        adam_(std::vector<torch::Tensor>{flat_},
              torch::optim::AdamOptions(o.lr).betas({o.beta1, o.beta2}).eps(o.eps)) {
    flat_.mutable_grad() = torch::from_blob(net.params().grads(), {net.params().size()});
    auto state = std::make_unique<torch::optim::AdamParamState>();
    state->exp_avg(torch::from_blob(m_.data(), {size()}));
    state->exp_avg_sq(torch::from_blob(v_.data(), {size()}));
    // the key torch::optim::Adam looks a parameter's state up by (LibTorch 1.13)
    adam_.state()[c10::guts::to_string(flat_.unsafeGetTensorImpl())] = std::move(state);
  }
  void step(float* /*params*/, const float* /*grads*/) override {
    // the arrays are the network's, which the parameters and their .grad() view
    torch::NoGradGuard no_grad;
    adam_.step();
    ++steps_;
    // Adam must have stepped the moments this Optimizer owns (a checkpoint writes them), not a
    // state of its own under another key
    if (steps_ == 1 && (adam_.state().size() != 1 || static_cast<torch::optim::AdamParamState&>(
                                                         *adam_.state().begin()->second).exp_avg().data_ptr() != m_.data()))
      throw std::runtime_error("torch::optim::Adam keeps its state under another key than LibTorch 1.13's: "
                               "this LibTorch is not supported by the torch backend");
  }
  void set_lr(double lr) override {
    Optimizer::set_lr(lr);
    for (auto& group : adam_.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  }
  void set_steps(std::int64_t steps) override {
    steps_ = steps;
    for (auto& [key, state] : adam_.state()) static_cast<torch::optim::AdamParamState&>(*state).step(steps);
  }

 private:
  torch::Tensor flat_;
  torch::optim::Adam adam_;
};

class TorchBackend final : public NetworkBackend {
 public:
  Backend kind() const override { return Backend::kTorch; }
  std::unique_ptr<nn::Network> network(const nn::MlpShape& shape) const override {
    return std::make_unique<TorchNetwork>(shape);
  }
  std::unique_ptr<Optimizer> adam(nn::Network& net, const AdamOptions& options) const override {
    auto* t = dynamic_cast<TorchNetwork*>(&net);
    if (!t) throw std::invalid_argument("the torch backend's Adam needs a torch network");
    return std::make_unique<TorchAdam>(*t, options);
  }
  void set_threads(int threads) const override { torch::set_num_threads(threads); }
};

const TorchBackend kTorchBackend;

}  // namespace

void register_torch_backend() { register_network_backend(kTorchBackend); }

}  // namespace spa
