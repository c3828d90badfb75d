#include "spa/core/event_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace spa {

namespace {

// --- CRC-32C, one table ---

std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t k = 0; k < 256; ++k) {
    std::uint32_t c = k;
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ ((c & 1) ? 0x82F63B78u : 0u);
    t[k] = c;
  }
  return t;
}

// --- the protobuf wire format, as much as the events need ---

enum Wire : std::uint32_t { kVarint = 0, kFixed64 = 1, kBytes = 2, kFixed32 = 5 };

void varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}
void key(std::string& out, std::uint32_t field, Wire wire) { varint(out, (static_cast<std::uint64_t>(field) << 3) | wire); }
void bytes_field(std::string& out, std::uint32_t field, std::string_view data) {
  key(out, field, kBytes);
  varint(out, data.size());
  out.append(data.data(), data.size());
}
template <class T>
void little_endian(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // x86-64 and AArch64 are little-endian, as the format is
  out.append(b, sizeof(T));
}
void double_field(std::string& out, std::uint32_t field, double v) {
  key(out, field, kFixed64);
  little_endian(out, v);
}
void float_field(std::string& out, std::uint32_t field, float v) {
  key(out, field, kFixed32);
  little_endian(out, v);
}
void varint_field(std::string& out, std::uint32_t field, std::uint64_t v) {
  key(out, field, kVarint);
  varint(out, v);
}

// Event { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5; }
std::string event(double wall_time, std::int64_t step, const std::string* file_version, const std::string* summary) {
  std::string e;
  double_field(e, 1, wall_time);
  if (step != 0) varint_field(e, 2, static_cast<std::uint64_t>(step));
  if (file_version) bytes_field(e, 3, *file_version);
  if (summary) bytes_field(e, 5, *summary);
  return e;
}

// google.protobuf.Value { double number_value = 2; string string_value = 3; bool bool_value = 4; }
std::string protobuf_value(const std::variant<double, std::string, bool>& v) {
  std::string out;
  if (const double* d = std::get_if<double>(&v)) double_field(out, 2, *d);
  else if (const std::string* s = std::get_if<std::string>(&v)) bytes_field(out, 3, *s);
  else varint_field(out, 4, std::get<bool>(v) ? 1 : 0);
  return out;
}

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "localhost";
  return host;
}

}  // namespace

std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc) {
  static const auto table = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t k = 0; k < size; ++k) crc = table[(crc ^ p[k]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

std::uint32_t masked_crc32c(const void* data, std::size_t size) {
  const std::uint32_t c = crc32c(data, size);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

std::string tf_record(std::string_view data) {
  std::string r;
  const std::uint64_t length = data.size();
  little_endian(r, length);
  little_endian(r, masked_crc32c(r.data(), 8));
  r.append(data.data(), data.size());
  little_endian(r, masked_crc32c(data.data(), data.size()));
  return r;
}

std::string file_version_event(double wall_time) {
  const std::string version = "brain.Event:2";
  return event(wall_time, 0, &version, nullptr);
}

std::string scalar_event(const std::string& tag, std::int64_t step, float value, double wall_time) {
  // Summary { repeated Value value = 1; }  Value { string tag = 1; float simple_value = 2; }
  std::string value_msg;
  bytes_field(value_msg, 1, tag);
  float_field(value_msg, 2, value);
  std::string summary;
  bytes_field(summary, 1, value_msg);
  return event(wall_time, step, nullptr, &summary);
}

std::string hparams_event(const std::vector<HParam>& hparams, const std::string& group_name, double wall_time) {
  // SessionStartInfo { map<string, google.protobuf.Value> hparams = 1; string group_name = 4;
  //                    double start_time_secs = 5; }, each map entry { key = 1; value = 2; }
  std::string start;
  for (const auto& h : hparams) {
    std::string entry;
    bytes_field(entry, 1, h.name);
    bytes_field(entry, 2, protobuf_value(h.value));
    bytes_field(start, 1, entry);
  }
  if (!group_name.empty()) bytes_field(start, 4, group_name);
  double_field(start, 5, wall_time);
  // HParamsPluginData { int32 version = 1 (0); SessionStartInfo session_start_info = 3; }
  std::string plugin_content;
  bytes_field(plugin_content, 3, start);
  // SummaryMetadata { PluginData plugin_data = 1 { string plugin_name = 1; bytes content = 2; } }
  std::string plugin_data;
  bytes_field(plugin_data, 1, "hparams");
  bytes_field(plugin_data, 2, plugin_content);
  std::string metadata;
  bytes_field(metadata, 1, plugin_data);
  // the plugin's NULL_TENSOR: TensorProto { dtype = DT_FLOAT (1); tensor_shape { dim { size 0 } } }
  std::string dim, shape, tensor;
  bytes_field(shape, 2, dim);
  varint_field(tensor, 1, 1);
  bytes_field(tensor, 2, shape);
  // Value { string tag = 1; TensorProto tensor = 8; SummaryMetadata metadata = 9; }
  std::string value_msg;
  bytes_field(value_msg, 1, "_hparams_/session_start_info");
  bytes_field(value_msg, 8, tensor);
  bytes_field(value_msg, 9, metadata);
  std::string summary;
  bytes_field(summary, 1, value_msg);
  return event(wall_time, 0, nullptr, &summary);
}

EventFileWriter::EventFileWriter(const std::filesystem::path& dir, double wall_time) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  path_ = dir / ("events.out.tfevents." + std::to_string(static_cast<long long>(std::floor(wall_time))) + "." +
                 host_name() + "." + std::to_string(::getpid()));
  // a second writer in the same second of the same process (a resume) takes the next name
  for (int k = 1; std::filesystem::exists(path_); ++k)
    path_ = dir / ("events.out.tfevents." + std::to_string(static_cast<long long>(std::floor(wall_time)) + k) + "." +
                   host_name() + "." + std::to_string(::getpid()));
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
  write(file_version_event(wall_time));
}

EventFileWriter::~EventFileWriter() {
  if (file_) std::fclose(file_);
}

void EventFileWriter::write(const std::string& e) {
  const std::string r = tf_record(e);
  if (std::fwrite(r.data(), 1, r.size(), file_) != r.size())
    throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
  bytes_ += static_cast<std::int64_t>(r.size());
}

void EventFileWriter::scalar(const std::string& tag, std::int64_t step, double value, double wall_time) {
  write(scalar_event(tag, step, static_cast<float>(value), wall_time));
}

void EventFileWriter::hparams(const std::vector<HParam>& hparams, const std::string& group_name, double wall_time) {
  write(hparams_event(hparams, group_name, wall_time));
}

void EventFileWriter::flush() {
  if (std::fflush(file_) != 0)
    throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
}

namespace {

std::uint64_t read_varint(std::string_view d, std::size_t& at) {
  std::uint64_t v = 0;
  for (int shift = 0; at < d.size() && shift < 64; shift += 7) {
    const auto b = static_cast<unsigned char>(d[at++]);
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
  throw std::invalid_argument("a truncated varint");
}

// calls f(field, wire, value-or-bytes) for each field of a message
template <class F>
void each_field(std::string_view d, F&& f) {
  for (std::size_t at = 0; at < d.size();) {
    const std::uint64_t k = read_varint(d, at);
    const auto field = static_cast<std::uint32_t>(k >> 3), wire = static_cast<std::uint32_t>(k & 7);
    if (wire == kVarint) {
      f(field, wire, read_varint(d, at), std::string_view());
    } else if (wire == kFixed64 || wire == kFixed32) {
      const std::size_t n = wire == kFixed64 ? 8 : 4;
      if (at + n > d.size()) throw std::invalid_argument("a truncated fixed field");
      at += n;
    } else if (wire == kBytes) {
      const std::uint64_t n = read_varint(d, at);
      if (at + n > d.size()) throw std::invalid_argument("a truncated field");
      f(field, wire, 0, d.substr(at, n));
      at += n;
    } else {
      throw std::invalid_argument("an unknown wire type");
    }
  }
}

}  // namespace

EventHead read_event_head(std::string_view event) {
  EventHead h;
  each_field(event, [&](std::uint32_t field, std::uint32_t wire, std::uint64_t v, std::string_view bytes) {
    if (field == 2 && wire == kVarint) h.step = static_cast<std::int64_t>(v);
    if (field == 5 && wire == kBytes && h.tag.empty())
      each_field(bytes, [&](std::uint32_t sf, std::uint32_t sw, std::uint64_t, std::string_view value) {
        if (sf == 1 && sw == kBytes && h.tag.empty())
          each_field(value, [&](std::uint32_t vf, std::uint32_t vw, std::uint64_t, std::string_view tag) {
            if (vf == 1 && vw == kBytes) h.tag = std::string(tag);
          });
      });
  });
  return h;
}

std::vector<std::filesystem::path> trim_event_files(const std::filesystem::path& dir, std::int64_t max_step,
                                                    const std::string& drop_prefix_at_max) {
  std::vector<std::filesystem::path> changed;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return changed;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("events.out.tfevents.", 0) != 0 || !entry.is_regular_file()) continue;
    std::FILE* in = std::fopen(entry.path().c_str(), "rb");
    if (!in) throw std::runtime_error("cannot read '" + entry.path().string() + "': " + std::strerror(errno));
    std::string data;
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, in)) > 0;) data.append(buf, n);
    std::fclose(in);
    std::string kept;
    bool dropped = false;
    for (std::size_t at = 0; at + 12 <= data.size();) {
      std::uint64_t length;
      std::uint32_t length_crc;
      std::memcpy(&length, data.data() + at, 8);
      std::memcpy(&length_crc, data.data() + at + 8, 4);
      if (length_crc != masked_crc32c(data.data() + at, 8) || at + 16 + length > data.size()) {
        dropped = true;  // a record cut short: the end of what was written
        break;
      }
      const std::string_view event(data.data() + at + 12, length);
      std::uint32_t data_crc;
      std::memcpy(&data_crc, data.data() + at + 12 + length, 4);
      if (data_crc != masked_crc32c(event.data(), event.size())) {
        dropped = true;
        break;
      }
      EventHead h;
      try {
        h = read_event_head(event);
      } catch (const std::invalid_argument&) {
        h = EventHead{};  // not ours to read: kept
      }
      const bool after = h.step > max_step ||
                         (h.step == max_step && !drop_prefix_at_max.empty() && h.tag.rfind(drop_prefix_at_max, 0) == 0);
      if (after) dropped = true;
      else kept.append(data, at, 16 + length);
      at += 16 + length;
    }
    if (!dropped && kept.size() == data.size()) continue;
    const auto tmp = entry.path().string() + ".tmp";
    std::FILE* out = std::fopen(tmp.c_str(), "wb");
    if (!out || std::fwrite(kept.data(), 1, kept.size(), out) != kept.size() || std::fclose(out) != 0)
      throw std::runtime_error("cannot rewrite '" + entry.path().string() + "': " + std::strerror(errno));
    std::filesystem::rename(tmp, entry.path());
    changed.push_back(entry.path());
  }
  std::sort(changed.begin(), changed.end());
  return changed;
}

}  // namespace spa
