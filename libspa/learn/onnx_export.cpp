// ONNX's protobuf messages as onnx/onnx.proto numbers their fields (ModelProto, GraphProto,
// NodeProto, TensorProto, ValueInfoProto, TypeProto, TensorShapeProto, OperatorSetIdProto,
// StringStringEntryProto). Weights go in raw_data: little-endian float32, as ONNX requires.

#include "spa/learn/onnx_export.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "spa/core/config_io.hpp"
#include "spa/core/version.hpp"

namespace spa {

static_assert(sizeof(float) == 4, "ONNX's FLOAT is IEEE float32");
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "raw_data is little-endian: the weights are copied as they lie");

std::string ProtoWriter::encode_varint(unsigned long long value) {
  std::string s;
  do {
    unsigned char byte = value & 0x7f;
    value >>= 7;
    if (value) byte |= 0x80;
    s.push_back(static_cast<char>(byte));
  } while (value);
  return s;
}

ProtoWriter& ProtoWriter::varint(int field, unsigned long long value) {
  out_ += encode_varint(static_cast<unsigned long long>(field) << 3 | 0);
  out_ += encode_varint(value);
  return *this;
}

ProtoWriter& ProtoWriter::bytes(int field, const std::string& value) {
  out_ += encode_varint(static_cast<unsigned long long>(field) << 3 | 2);
  out_ += encode_varint(value.size());
  out_ += value;
  return *this;
}

namespace {

enum : int { kFloat = 1, kInt64 = 7 };  // TensorProto.DataType

// TensorProto: dims = 1, data_type = 2, name = 8, raw_data = 9
ProtoWriter tensor(const std::string& name, const std::vector<std::int64_t>& dims, int type, const void* data,
                   std::size_t bytes) {
  ProtoWriter t;
  for (auto d : dims) t.varint(1, static_cast<unsigned long long>(d));
  t.varint(2, static_cast<unsigned long long>(type));
  t.bytes(8, name);
  t.bytes(9, std::string(static_cast<const char*>(data), bytes));
  return t;
}

// NodeProto: input = 1, output = 2, name = 3, op_type = 4
ProtoWriter node(const std::string& op, const std::vector<std::string>& inputs, const std::string& output) {
  ProtoWriter n;
  for (const auto& i : inputs) n.bytes(1, i);
  n.bytes(2, output);
  n.bytes(3, output);
  n.bytes(4, op);
  return n;
}

// ValueInfoProto {name = 1, type = 2}: TypeProto {tensor_type = 1}: Tensor {elem_type = 1,
// shape = 2}: TensorShapeProto {dim = 1}: Dimension {dim_value = 1 | dim_param = 2}; a dim < 0
// is the free dimension `free`
ProtoWriter float_value(const std::string& name, const std::vector<std::int64_t>& dims, const std::string& free) {
  ProtoWriter shape;
  for (auto d : dims) {
    ProtoWriter dim;
    if (d < 0) dim.bytes(2, free);
    else dim.varint(1, static_cast<unsigned long long>(d));
    shape.message(1, dim);
  }
  ProtoWriter tensor_type;
  tensor_type.varint(1, kFloat).message(2, shape);
  ProtoWriter type;
  type.message(1, tensor_type);
  ProtoWriter v;
  v.bytes(1, name).message(2, type);
  return v;
}

}  // namespace

std::string actor_onnx_model(const ActorWeights& w, const std::vector<std::pair<std::string, std::string>>& metadata) {
  const std::vector<std::int64_t> widths = checked_actor_widths(w, "export_actor_onnx");
  const std::int64_t g = w.num_agents;

  ProtoWriter graph;
  // GraphProto: node = 1, name = 2, initializer = 5, doc_string = 10, input = 11, output = 12
  std::string h = kOnnxInput;
  // per-agent actors: [agents, in] -> [agents, 1, in], so that one MatMul with the stacked
  // weights [agents, in, out] applies agent i's layer to row i
  if (!w.shared) {
    const std::int64_t shape[3] = {g, 1, w.obs_dim};
    graph.message(5, tensor("rows_as_batches", {3}, kInt64, shape, sizeof shape));
    graph.message(1, node("Reshape", {h, "rows_as_batches"}, "input_batched"));
    h = "input_batched";
  }
  const float* p = w.params.data();
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) {
    const std::int64_t in = widths[k], out = widths[k + 1];
    const std::string layer = "layer" + std::to_string(k);
    // nn::Mlp's layout: every agent's weight [in, out] (used as x W), then every agent's bias
    const auto wdims = w.shared ? std::vector<std::int64_t>{in, out} : std::vector<std::int64_t>{g, in, out};
    const auto bdims = w.shared ? std::vector<std::int64_t>{out} : std::vector<std::int64_t>{g, 1, out};
    graph.message(5, tensor(layer + ".weight", wdims, kFloat, p, sizeof(float) * g * in * out));
    p += g * in * out;
    graph.message(5, tensor(layer + ".bias", bdims, kFloat, p, sizeof(float) * g * out));
    p += g * out;
    graph.message(1, node("MatMul", {h, layer + ".weight"}, layer + ".matmul"));
    graph.message(1, node("Add", {layer + ".matmul", layer + ".bias"}, layer + ".pre"));
    // every layer's output goes through tanh, the last one's too (actions in [-1, 1])
    const bool last = k + 2 == widths.size();
    const std::string y = last && w.shared ? kOnnxOutput : layer + ".out";
    graph.message(1, node("Tanh", {layer + ".pre"}, y));
    h = y;
  }
  if (!w.shared) {
    const std::int64_t shape[2] = {g, w.act_dim};
    graph.message(5, tensor("batches_as_rows", {2}, kInt64, shape, sizeof shape));
    graph.message(1, node("Reshape", {h, "batches_as_rows"}, kOnnxOutput));
  }
  graph.bytes(2, "spa_marl_actor");
  graph.bytes(10, w.shared ? "one actor shared by every agent: observations [agents, obs_dim] -> actions [agents, act_dim]"
                           : "one actor per agent: row i of observations [agents, obs_dim] is agent i's");
  const std::int64_t rows = w.shared ? -1 : g;
  graph.message(11, float_value(kOnnxInput, {rows, w.obs_dim}, "agents"));
  graph.message(12, float_value(kOnnxOutput, {rows, w.act_dim}, "agents"));

  // ModelProto: ir_version = 1, producer_name = 2, producer_version = 3, doc_string = 6,
  // graph = 7, opset_import = 8 (OperatorSetIdProto: domain = 1, version = 2),
  // metadata_props = 14 (StringStringEntryProto: key = 1, value = 2)
  ProtoWriter model;
  model.varint(1, kOnnxIrVersion);
  model.bytes(2, "spa-marl");
  model.bytes(3, std::string(version()) + " (commit " + build_commit() + ")");
  model.bytes(6, "spa-marl's trained actors (spa-cli export --format onnx)");
  model.message(7, graph);
  ProtoWriter opset;
  opset.bytes(1, "").varint(2, kOnnxOpset);
  model.message(8, opset);
  std::string hidden;
  for (int x : w.hidden) hidden += (hidden.empty() ? "" : ",") + std::to_string(x);
  std::vector<std::pair<std::string, std::string>> props = {
      {"format", kActorExportFormat},       {"num_agents", std::to_string(w.num_agents)},
      {"obs_dim", std::to_string(w.obs_dim)}, {"act_dim", std::to_string(w.act_dim)},
      {"hidden", hidden},                   {"shared", w.shared ? "true" : "false"}};
  props.insert(props.end(), metadata.begin(), metadata.end());
  for (const auto& [key, value] : props) {
    ProtoWriter entry;
    entry.bytes(1, key).bytes(2, value);
    model.message(14, entry);
  }
  return model.str();
}

void export_actor_onnx(const ActorWeights& weights, const std::vector<std::pair<std::string, std::string>>& metadata,
                       const std::filesystem::path& out) {
  write_file_atomic(out, actor_onnx_model(weights, metadata));
}

}  // namespace spa
