#include "spa/nn/mlp.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace spa::nn {

namespace {

std::vector<Dense> build(Parameters& params, const std::string& prefix, std::int64_t in,
                         const std::vector<std::int64_t>& widths) {
  std::vector<Dense> layers;
  for (std::size_t k = 0; k < widths.size(); ++k)
    layers.emplace_back(params, prefix + "layer" + std::to_string(k), k == 0 ? in : widths[k - 1],
                        widths[k]);
  return layers;
}

void check(const MlpShape& s) {
  const SetInput& set = s.set;
  if (set.heads != 0)
    throw std::invalid_argument("Mlp: a set pooled by attention (" + std::to_string(set.heads) +
                                " heads) is a torch network; this runtime pools by mean (heads 0)");
  const bool set_ok = set.members == 0 ||
                      (set.members > 0 && set.member_in >= 1 && !set.encoder.empty() &&
                       set.presence < set.member_in && s.in >= set.members * set.member_in);
  if (s.groups < 1 || s.in < 1 || s.out < 1 || !set_ok)
    throw std::invalid_argument("Mlp: groups, in and out must be >= 1 and a set input must fit "
                                "the row, got groups " + std::to_string(s.groups) + ", in " +
                                std::to_string(s.in) + ", out " + std::to_string(s.out) +
                                ", set of " + std::to_string(set.members) + " x " +
                                std::to_string(set.member_in));
}

// layers in order, a tanh after each but the last, and after the last too when tanh_last (its
// pre-activation kept in *pre when pre is not null)
const Tensor3& forward_stack(const std::vector<Dense>& layers, const Parameters& params,
                             const Tensor3& x, std::vector<Tensor3>& out, Tensor3* pre,
                             bool tanh_last) {
  const std::size_t L = layers.size();
  out.resize(L);
  for (std::size_t k = 0; k < L; ++k) {
    const Tensor3& h = k == 0 ? x : out[k - 1];
    const bool last = k + 1 == L;
    if (last && tanh_last && pre) {
      layers[k].forward(params, h, *pre);
      Tanh::forward(*pre, out[k]);
    } else {
      layers[k].forward(params, h, out[k]);
      if (!last || tanh_last) Tanh::forward(out[k], out[k]);
    }
  }
  return out.back();
}

// the backward of forward_stack from dL/d(output) (or, when grad_is_pre, from dL/d of the last
// layer's pre-activation); returns dL/dx when input_grad, else null
const Tensor3* backward_stack(const std::vector<Dense>& layers, Parameters& params,
                              const Tensor3& x, const std::vector<Tensor3>& out, bool tanh_last,
                              const Tensor3& grad_out, bool grad_is_pre, bool param_grads,
                              bool input_grad, std::vector<Tensor3>& grad_pre,
                              std::vector<Tensor3>& grad_in, std::vector<float>& scratch) {
  const auto L = static_cast<std::int64_t>(layers.size());
  grad_pre.resize(L);
  grad_in.resize(L);
  const Tensor3* g = &grad_out;  // dL/d(output of layer k)
  for (std::int64_t k = L - 1; k >= 0; --k) {
    const bool last = k + 1 == L;
    const bool has_tanh = !last || tanh_last;
    if (has_tanh && !(last && grad_is_pre)) {
      Tanh::backward(*g, out[k], grad_pre[k]);
      g = &grad_pre[k];
    }
    const Tensor3& h = k == 0 ? x : out[k - 1];
    Tensor3* g_in = k == 0 && !input_grad ? nullptr : &grad_in[k];
    layers[k].backward(params, h, *g, param_grads, g_in, scratch);
    if (!g_in) return nullptr;
    g = g_in;
  }
  return g;
}

MlpTape& mlp_tape(Tape& t) {
  auto* tape = dynamic_cast<MlpTape*>(&t);
  if (!tape) throw std::invalid_argument("Mlp: the tape is not an MlpTape (a tape of another network kind)");
  return *tape;
}

}  // namespace

Mlp::Mlp(MlpShape shape)
    : shape_(std::move(shape)), params_(shape_.groups), pool_(std::max<std::int64_t>(shape_.set.members, 1)) {
  check(shape_);
  std::vector<std::int64_t> widths = shape_.hidden;
  widths.push_back(shape_.out);
  if (has_set()) {
    encoder_ = build(params_, "encoder.", shape_.set.member_in, shape_.set.encoder);
    layers_ = build(params_, "", own_in() + shape_.set.encoder.back(), widths);
  } else {
    layers_ = build(params_, "", shape_.in, widths);
  }
}

void Mlp::reset_parameters(Rng& rng) {
  for (std::int64_t g = 0; g < shape_.groups; ++g) {
    for (const Dense& layer : encoder_) layer.init_group(params_, g, rng);
    for (const Dense& layer : layers_) layer.init_group(params_, g, rng);
  }
}

const Tensor3& Mlp::forward(const Tensor3& x, Tape& t) const {
  MlpTape& tape = mlp_tape(t);
  if ((x.groups != shape_.groups && shape_.groups != 1) || x.cols != shape_.in)
    throw std::invalid_argument("Mlp::forward: expected [" +
                                (shape_.groups == 1 ? std::string("groups") : std::to_string(shape_.groups)) +
                                ", rows, " + std::to_string(shape_.in) + "], got [" +
                                std::to_string(x.groups) + ", " + std::to_string(x.rows) + ", " +
                                std::to_string(x.cols) + "]");
  tape.input = &x;
  if (!has_set()) return forward_stack(layers_, params_, x, tape.out, &tape.out_pre, shape_.tanh_output);

  // split each row into its own columns and its records (the records of row r are rows
  // r K .. r K + K - 1 of tape.members: the layout MeanPool pools)
  const SetInput& set = shape_.set;
  const std::int64_t G = x.groups, R = x.rows, K = set.members, M = set.member_in, own = own_in();
  tape.own.resize(G, R, own);
  tape.members.resize(G, R * K, M);
  tape.mask.resize(G, R * K, 1);
  for (std::int64_t g = 0; g < G; ++g)
    for (std::int64_t r = 0; r < R; ++r) {
      set_columns(tape.own, g, r, 0, x.row(g, r), own);
      std::copy_n(x.row(g, r) + own, K * M, tape.members.row(g, r * K));
      for (std::int64_t s = 0; s < K; ++s)
        tape.mask.at(g, r * K + s, 0) = set.presence < 0 ? 1.0f : x.row(g, r)[own + s * M + set.presence];
    }
  const Tensor3& encoded = forward_stack(encoder_, params_, tape.members, tape.encoder_out, nullptr, true);
  pool_.forward(encoded, &tape.mask, tape.pooled);
  Concat::forward({&tape.own, &tape.pooled}, tape.joined);
  return forward_stack(layers_, params_, tape.joined, tape.out, &tape.out_pre, shape_.tanh_output);
}

const Tensor3* Mlp::backward(Tape& t, const Tensor3& grad_out, bool param_grads,
                             bool input_grad, bool grad_is_pre) {
  MlpTape& tape = mlp_tape(t);
  if (!tape.input || static_cast<std::int64_t>(tape.out.size()) != num_layers())
    throw std::invalid_argument("Mlp::backward: the tape holds no forward pass");
  if (!has_set())
    return backward_stack(layers_, params_, *tape.input, tape.out, shape_.tanh_output, grad_out,
                          grad_is_pre, param_grads, input_grad, tape.grad_pre, tape.grad_in,
                          tape.scratch);

  // the MLP proper, then through the pooling into the encoder
  const std::int64_t own = own_in(), E = shape_.set.encoder.back();
  const Tensor3* g_joined = backward_stack(layers_, params_, tape.joined, tape.out, shape_.tanh_output,
                                           grad_out, grad_is_pre, param_grads, true,
                                           tape.grad_pre, tape.grad_in, tape.scratch);
  Concat::backward(*g_joined, own, E, tape.grad_pooled);
  pool_.backward(tape.grad_pooled, &tape.mask, tape.grad_encoded);
  const Tensor3* g_members = backward_stack(encoder_, params_, tape.members, tape.encoder_out, true,
                                            tape.grad_encoded, false, param_grads, input_grad,
                                            tape.encoder_grad_pre, tape.encoder_grad_in, tape.scratch);
  if (!input_grad) return nullptr;
  // dL/dx: the own columns' from the MLP's input, the records' from the encoder's
  const std::int64_t G = g_joined->groups, rows = g_joined->rows, KM = shape_.set.members * shape_.set.member_in;
  tape.grad_input.resize(G, rows, shape_.in);
  for (std::int64_t g = 0; g < G; ++g)
    for (std::int64_t r = 0; r < rows; ++r) {
      set_columns(tape.grad_input, g, r, 0, g_joined->row(g, r), own);
      set_columns(tape.grad_input, g, r, own, g_members->row(g, r * shape_.set.members), KM);
    }
  return &tape.grad_input;
}

const Tensor3& Mlp::pre_output(const Tape& t) const {
  return mlp_tape(const_cast<Tape&>(t)).out_pre;
}

}  // namespace spa::nn
