#pragma once
// The checkpoint container: a magic header, the payload length and a checksum, then named blobs.
// Writing goes through a temporary file that is flushed, synced and renamed, so the previous
// checkpoint stays valid until the new one is complete. Reading checks magic, version, length
// and checksum before anything is used, so a truncated or corrupted file is an error up front.
//
// Layout (little-endian):  "SPAMARL-CKPT\n\0\0\0" (16 bytes) | u32 version | u32 flags |
//   u64 payload bytes | u64 checksum of the payload | payload = records
//   record = u32 name length | name | u64 data length | data

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "spa/nn/flat_adam.hpp"
#include "spa/nn/parameters.hpp"

namespace spa {

/// A checkpoint's flag: it holds the replay buffer and every network and optimiser (a run's
/// latest.ckpt, which --resume and --init-from read), not the actors alone.
inline constexpr std::uint32_t kResumable = 1;

class CheckpointWriter {
 public:
  /// Opens a temporary file beside `path`. Throws std::runtime_error on I/O failure.
  explicit CheckpointWriter(std::filesystem::path path, std::uint32_t flags = 0);
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  void put(std::string_view name, const void* data, std::size_t bytes);
  void put(std::string_view name, std::string_view text) { put(name, text.data(), text.size()); }
  /// Completes the header, syncs and renames onto the final path.
  void commit();

 private:
  void write(const void* data, std::size_t bytes);
  /// Closes and removes the temporary file, then throws std::runtime_error naming both files.
  [[noreturn]] void fail(int err);
  std::filesystem::path path_, tmp_;
  std::FILE* file_ = nullptr;
  std::uint64_t payload_ = 0;
  std::uint64_t hash_;
};

class CheckpointReader {
 public:
  /// Verifies the whole file. Throws std::invalid_argument naming the path when the file is
  /// missing, not a checkpoint, of another version, truncated or corrupted.
  explicit CheckpointReader(std::filesystem::path path);
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;

  std::uint32_t flags() const { return flags_; }
  std::size_t size_of(std::string_view name) const;
  /// Reads blob `name` into dst, which must hold exactly `bytes` (std::invalid_argument otherwise).
  void get(std::string_view name, void* dst, std::size_t bytes) const;
  std::string get_text(std::string_view name) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Entry {
    std::uint64_t offset, bytes;
  };
  const Entry& entry(std::string_view name) const;
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint32_t flags_ = 0;
  std::map<std::string, Entry> index_;
};

/// The checkpoint's checksum: a 64-bit hash over the bytes, fed in pieces of any size.
std::uint64_t checkpoint_hash(std::uint64_t state, const void* data, std::size_t bytes);
constexpr std::uint64_t kCheckpointHashSeed = 0x5350414D41524C31ULL;

/// Each of `params`' tensors as the record "<prefix>.<tensor name>" (e.g. learner.actor.layer0.weight):
/// its shape [groups, rows, cols] as three int64, then its floats, taken from `data` (the values,
/// or an array laid out like them: a gradient, an optimiser moment).
void save_tensors(CheckpointWriter& out, const std::string& prefix, const nn::Parameters& params,
                  const float* data);
/// Reads what save_tensors wrote into `data`; std::invalid_argument naming the checkpoint, the
/// tensor and both shapes when they differ, or the record when it is missing.
void load_tensors(const CheckpointReader& in, const std::string& prefix,
                  const nn::Parameters& params, float* data);
/// A network's values under `prefix` and its Adam state under "<prefix>_adam" (.m, .v: tensors
/// named like the network's; .steps).
void save_network(CheckpointWriter& out, const std::string& prefix, const nn::Parameters& params,
                  const Optimizer& adam);
void load_network(const CheckpointReader& in, const std::string& prefix, nn::Parameters& params,
                  Optimizer& adam);

}  // namespace spa
