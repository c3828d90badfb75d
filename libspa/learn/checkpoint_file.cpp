#include "spa/learn/checkpoint_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <unistd.h>
#include <vector>

namespace spa {

namespace {

constexpr char kMagic[16] = {'S', 'P', 'A', 'M', 'A', 'R', 'L', '-',
                             'C', 'K', 'P', 'T', '\n', 0, 0, 0};
// 2: the replay buffer keeps each o' once (buffer_layout, end_obs, next_row)
// 3: networks and optimiser moments as named tensors with their shapes (save_tensors)
constexpr std::uint32_t kVersion = 3;
constexpr std::size_t kHeaderBytes = 16 + 4 + 4 + 8 + 8;

}  // namespace

std::uint64_t checkpoint_hash(std::uint64_t h, const void* data, std::size_t bytes) {
  // FNV-1a over bytes: order-sensitive and independent of how the stream is split
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) {
    h ^= p[k];
    h *= 0x100000001B3ULL;
  }
  return h;
}

CheckpointWriter::CheckpointWriter(std::filesystem::path path, std::uint32_t flags)
    : path_(std::move(path)), hash_(kCheckpointHashSeed) {
  tmp_ = path_.string() + ".tmp." + std::to_string(::getpid());
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) fail(errno);
  char header[kHeaderBytes] = {};
  std::memcpy(header, kMagic, 16);
  std::memcpy(header + 16, &kVersion, 4);
  std::memcpy(header + 20, &flags, 4);
  if (std::fwrite(header, 1, kHeaderBytes, file_) != kHeaderBytes) fail(errno);
}

void CheckpointWriter::fail(int err) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
  throw std::runtime_error("cannot write checkpoint '" + path_.string() + "' (through '" +
                           tmp_.string() + "'): " + std::strerror(err) + "; the previous '" +
                           path_.filename().string() + "', if any, is unchanged");
}

CheckpointWriter::~CheckpointWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void CheckpointWriter::write(const void* data, std::size_t bytes) {
  if (bytes == 0) return;
  if (std::fwrite(data, 1, bytes, file_) != bytes) fail(errno);
  hash_ = checkpoint_hash(hash_, data, bytes);
  payload_ += bytes;
}

void CheckpointWriter::put(std::string_view name, const void* data, std::size_t bytes) {
  const auto name_len = static_cast<std::uint32_t>(name.size());
  const auto len = static_cast<std::uint64_t>(bytes);
  write(&name_len, 4);
  write(name.data(), name.size());
  write(&len, 8);
  write(data, bytes);
}

void CheckpointWriter::commit() {
  const bool ok = std::fseek(file_, 24, SEEK_SET) == 0 && std::fwrite(&payload_, 8, 1, file_) == 1 &&
                  std::fwrite(&hash_, 8, 1, file_) == 1 && std::fflush(file_) == 0 &&
                  ::fsync(fileno(file_)) == 0;
  if (!ok) fail(errno);
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmp_, ec);
    throw std::runtime_error("cannot rename checkpoint onto '" + path_.string() +
                             "': " + ec.message());
  }
}

CheckpointReader::CheckpointReader(std::filesystem::path path) : path_(std::move(path)) {
  const std::string where = "checkpoint '" + path_.string() + "'";
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_) throw std::invalid_argument("cannot read " + where + ": " + std::strerror(errno));
  char header[kHeaderBytes];
  if (std::fread(header, 1, kHeaderBytes, file_) != kHeaderBytes ||
      std::memcmp(header, kMagic, 16) != 0)
    throw std::invalid_argument(where + " is not a spa-marl checkpoint (bad magic header)");
  std::uint32_t version = 0;
  std::uint64_t payload = 0, expected_hash = 0;
  std::memcpy(&version, header + 16, 4);
  std::memcpy(&flags_, header + 20, 4);
  std::memcpy(&payload, header + 24, 8);
  std::memcpy(&expected_hash, header + 32, 8);
  if (version != kVersion)
    throw std::invalid_argument(
        where + " has format version " + std::to_string(version) + ", expected " +
        std::to_string(kVersion) +
        (version < kVersion ? " (it was written by an older spa-cli; since version 3 the networks "
                              "are stored as named tensors: resume or evaluate it with the build "
                              "that wrote it, or train again)"
                            : " (it was written by a newer spa-cli)"));
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path_, ec);
  if (ec || file_bytes != kHeaderBytes + payload)
    throw std::invalid_argument(where + " is truncated or padded: " + std::to_string(file_bytes) +
                                " bytes, header says " + std::to_string(kHeaderBytes + payload));

  // one pass: checksum and the record index
  std::vector<unsigned char> chunk(1 << 20);
  std::uint64_t hash = kCheckpointHashSeed;
  for (std::uint64_t done = 0; done < payload;) {
    const auto want = static_cast<std::size_t>(std::min<std::uint64_t>(chunk.size(), payload - done));
    if (std::fread(chunk.data(), 1, want, file_) != want)
      throw std::invalid_argument(where + " cannot be read to its end (truncated?)");
    hash = checkpoint_hash(hash, chunk.data(), want);
    done += want;
  }
  if (hash != expected_hash)
    throw std::invalid_argument(where + " is corrupted: checksum mismatch");

  std::uint64_t pos = kHeaderBytes;
  const std::uint64_t end = kHeaderBytes + payload;
  while (pos < end) {
    std::uint32_t name_len = 0;
    std::uint64_t len = 0;
    std::fseek(file_, static_cast<long>(pos), SEEK_SET);
    if (end - pos < 12 || std::fread(&name_len, 4, 1, file_) != 1 || end - pos - 4 < name_len + 8u)
      throw std::invalid_argument(where + " has a malformed record at byte " + std::to_string(pos));
    std::string name(name_len, '\0');
    if (std::fread(name.data(), 1, name_len, file_) != name_len || std::fread(&len, 8, 1, file_) != 1)
      throw std::invalid_argument(where + " has a malformed record at byte " + std::to_string(pos));
    const std::uint64_t data_at = pos + 4 + name_len + 8;
    if (len > end - data_at)
      throw std::invalid_argument(where + " has a record '" + name + "' past the end");
    index_[name] = {data_at, len};
    pos = data_at + len;
  }
}

CheckpointReader::~CheckpointReader() {
  if (file_) std::fclose(file_);
}

const CheckpointReader::Entry& CheckpointReader::entry(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end())
    throw std::invalid_argument("checkpoint '" + path_.string() + "' has no record '" +
                                std::string(name) + "'");
  return it->second;
}

std::size_t CheckpointReader::size_of(std::string_view name) const {
  return static_cast<std::size_t>(entry(name).bytes);
}

void CheckpointReader::get(std::string_view name, void* dst, std::size_t bytes) const {
  const Entry& e = entry(name);
  if (e.bytes != bytes)
    throw std::invalid_argument("checkpoint '" + path_.string() + "' record '" +
                                std::string(name) + "' has " + std::to_string(e.bytes) +
                                " bytes, expected " + std::to_string(bytes) +
                                " (shapes differ from this configuration)");
  if (bytes == 0) return;
  if (std::fseek(file_, static_cast<long>(e.offset), SEEK_SET) != 0 ||
      std::fread(dst, 1, bytes, file_) != bytes)
    throw std::runtime_error("cannot read record '" + std::string(name) + "' of checkpoint '" +
                             path_.string() + "'");
}

std::string CheckpointReader::get_text(std::string_view name) const {
  std::string out(size_of(name), '\0');
  get(name, out.data(), out.size());
  return out;
}

namespace {

std::string shape_text(const std::int64_t* s) {
  return "[" + std::to_string(s[0]) + ", " + std::to_string(s[1]) + ", " + std::to_string(s[2]) + "]";
}

}  // namespace

void save_tensors(CheckpointWriter& out, const std::string& prefix, const nn::Parameters& params,
                  const float* data) {
  std::vector<unsigned char> record;
  for (const auto& t : params.tensors()) {
    const std::int64_t shape[3] = {params.groups(), t.rows, t.cols};
    const std::size_t floats = static_cast<std::size_t>(params.groups() * t.per_group());
    record.resize(sizeof(shape) + floats * sizeof(float));
    std::memcpy(record.data(), shape, sizeof(shape));
    std::memcpy(record.data() + sizeof(shape), data + t.offset, floats * sizeof(float));
    out.put(prefix + "." + t.name, record.data(), record.size());
  }
}

void load_tensors(const CheckpointReader& in, const std::string& prefix,
                  const nn::Parameters& params, float* data) {
  std::vector<unsigned char> record;
  for (const auto& t : params.tensors()) {
    const std::string name = prefix + "." + t.name;
    const std::int64_t expected[3] = {params.groups(), t.rows, t.cols};
    const std::size_t floats = static_cast<std::size_t>(params.groups() * t.per_group());
    const std::size_t bytes = in.size_of(name);
    std::int64_t shape[3] = {0, 0, 0};
    if (bytes >= sizeof(shape)) {
      record.resize(bytes);
      in.get(name, record.data(), bytes);
      std::memcpy(shape, record.data(), sizeof(shape));
    }
    if (bytes != sizeof(shape) + floats * sizeof(float) ||
        std::memcmp(shape, expected, sizeof(shape)) != 0)
      throw std::invalid_argument("checkpoint '" + in.path().string() + "': tensor '" + name +
                                  "' has shape " + shape_text(shape) + ", this configuration's is " +
                                  shape_text(expected));
    std::memcpy(data + t.offset, record.data() + sizeof(shape), floats * sizeof(float));
  }
}

void save_network(CheckpointWriter& out, const std::string& prefix, const nn::Parameters& params,
                  const Optimizer& adam) {
  save_tensors(out, prefix, params, params.values());
  save_tensors(out, prefix + "_adam.m", params, adam.first_moment().data());
  save_tensors(out, prefix + "_adam.v", params, adam.second_moment().data());
  const std::int64_t steps = adam.steps();
  out.put(prefix + "_adam.steps", &steps, sizeof(steps));
}

void load_network(const CheckpointReader& in, const std::string& prefix, nn::Parameters& params,
                  Optimizer& adam) {
  load_tensors(in, prefix, params, params.values());
  load_tensors(in, prefix + "_adam.m", params, adam.first_moment().data());
  load_tensors(in, prefix + "_adam.v", params, adam.second_moment().data());
  std::int64_t steps = 0;
  in.get(prefix + "_adam.steps", &steps, sizeof(steps));
  adam.set_steps(steps);
}

}  // namespace spa
