#include <catch2/catch.hpp>

#include <cstring>
#include <stdexcept>
#include <string>

#include "spa/learn/onnx_export.hpp"

using spa::ProtoWriter;

namespace {

std::string hex(const std::string& s) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("onnx export: protobuf's varints and fields, by hand", "[onnx_export]") {
  // protobuf's encoding guide: 1 -> 01, 150 -> 96 01, 300 -> ac 02
  CHECK(hex(ProtoWriter::encode_varint(0)) == "00");
  CHECK(hex(ProtoWriter::encode_varint(1)) == "01");
  CHECK(hex(ProtoWriter::encode_varint(150)) == "9601");
  CHECK(hex(ProtoWriter::encode_varint(300)) == "ac02");
  CHECK(hex(ProtoWriter::encode_varint(~0ull)) == "ffffffffffffffffff01");
  // field 1 varint 150: tag (1 << 3 | 0) = 08; field 2 "testing": tag 12, length 07
  ProtoWriter w;
  w.varint(1, 150).bytes(2, "testing");
  CHECK(hex(w.str()) == "089601" "1207" "74657374696e67");
  // a nested message is length-delimited: field 3 holding {1: 150} is 1a 03 08 96 01
  ProtoWriter inner, outer;
  inner.varint(1, 150);
  outer.message(3, inner);
  CHECK(hex(outer.str()) == "1a03089601");
  // field numbers past 15 take a two-byte tag: 14 << 3 | 2 = 0x72, 16 << 3 | 0 = 0x80 0x01
  ProtoWriter high;
  high.bytes(14, "").varint(16, 1);
  CHECK(hex(high.str()) == "7200" "800101");
}

TEST_CASE("onnx export: a one-agent actor's model, its header and weights", "[onnx_export]") {
  spa::ActorWeights w;
  w.num_agents = 1;
  w.obs_dim = 2;
  w.act_dim = 1;
  w.hidden = {};
  w.params = {0.5f, -1.0f, 0.25f};  // W [2, 1], then b [1]
  const std::string m = spa::actor_onnx_model(w, {{"env_name", "test"}});
  // ModelProto starts with ir_version (field 1) = 8
  CHECK(hex(m.substr(0, 2)) == "0808");
  // the weight's TensorProto: dims [1, 2, 1] (field 1, one varint each), FLOAT (field 2 = 1),
  // its name (field 8, 13 bytes), raw_data (field 9, 8 bytes): its two floats, little-endian
  float wdata[2] = {0.5f, -1.0f};
  std::string raw(reinterpret_cast<const char*>(wdata), sizeof wdata);
  CHECK(contains(m, std::string("\x08\x01\x08\x02\x08\x01\x10\x01\x42\x0d", 10) + "layer0.weight" +
                        std::string("\x4a\x08", 2) + raw));
  // the opset import {domain "", version 13}: field 8, length 4: 0a 00 10 0d
  CHECK(contains(m, std::string("\x42\x04\x0a\x00\x10\x0d", 6)));
  // metadata entries {key, value}: field 14
  CHECK(contains(m, std::string("\x72\x10\x0a\x08", 4) + "env_name" + std::string("\x12\x04", 2) + "test"));
  CHECK(contains(m, "spa-marl-actor/1"));
  CHECK(contains(m, "Reshape"));  // per-agent: [agents, 1, in] batches
  CHECK(contains(m, "Tanh"));

  w.shared = true;
  const std::string shared = spa::actor_onnx_model(w, {});
  CHECK_FALSE(contains(shared, "Reshape"));  // one actor: plain [agents, in] x [in, out]
  CHECK(contains(shared, "agents"));         // the free dimension's name
}

TEST_CASE("onnx export: parameters that do not fit the shapes are refused", "[onnx_export]") {
  spa::ActorWeights w;
  w.num_agents = 2;
  w.obs_dim = 3;
  w.act_dim = 2;
  w.hidden = {4};
  w.params.assign(2 * (3 * 4 + 4 + 4 * 2 + 2), 0.0f);
  CHECK_NOTHROW(spa::actor_onnx_model(w, {}));
  w.params.pop_back();
  CHECK_THROWS_WITH(spa::actor_onnx_model(w, {}), Catch::StartsWith("export_actor_onnx: 51 parameters") && Catch::Contains("and 52 parameters"));
  w.params.push_back(0.0f);
  w.shared = true;  // a shared actor is one network
  CHECK_THROWS_AS(spa::actor_onnx_model(w, {}), std::invalid_argument);
}
