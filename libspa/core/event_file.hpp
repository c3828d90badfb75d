#pragma once
// TensorBoard's event files, written without TensorBoard or protobuf: a file is a sequence of
// TFRecords (little-endian uint64 length, the masked CRC-32C of those 8 bytes, the data, the
// masked CRC-32C of the data), each record an Event protobuf (tensorboard/compat/proto/event.proto)
// encoded here by hand: the file-version event first ("brain.Event:2"), then summaries of scalar
// values (Summary.Value.simple_value, which TensorBoard's loader turns into its scalar plugin's
// data) and one hparams session-start summary (tensorboard/plugins/hparams/plugin_data.proto),
// which the HParams dashboard reads. Torch-free.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace spa {

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) of `size` bytes, continuing `crc`.
std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc = 0);
/// TFRecord's masked CRC: rotate right by 15, plus 0xa282ead8.
std::uint32_t masked_crc32c(const void* data, std::size_t size);
/// One TFRecord around `data`.
std::string tf_record(std::string_view data);

/// One hyper-parameter of the HParams dashboard: a number, a string or a flag.
struct HParam {
  std::string name;
  std::variant<double, std::string, bool> value;
};

/// The encoded Event protobufs the writer writes (tests compare them with hand-made bytes).
std::string file_version_event(double wall_time);
std::string scalar_event(const std::string& tag, std::int64_t step, float value, double wall_time);
std::string hparams_event(const std::vector<HParam>& hparams, const std::string& group_name, double wall_time);

class EventFileWriter {
 public:
  /// Creates `dir` and a new event file in it, events.out.tfevents.<seconds>.<host>.<pid>
  /// (TensorBoard reads every file of a directory in name order), whose first record is the
  /// file-version event. std::runtime_error naming the file when it cannot be written.
  EventFileWriter(const std::filesystem::path& dir, double wall_time);
  ~EventFileWriter();
  EventFileWriter(const EventFileWriter&) = delete;
  EventFileWriter& operator=(const EventFileWriter&) = delete;

  void scalar(const std::string& tag, std::int64_t step, double value, double wall_time);
  void hparams(const std::vector<HParam>& hparams, const std::string& group_name, double wall_time);
  /// Writes what is buffered to the file (std::runtime_error when the disk refuses it).
  void flush();
  std::int64_t bytes() const { return bytes_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void write(const std::string& event);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::int64_t bytes_ = 0;
};

/// A resumed run's event files in `dir` (this writer's, events.out.tfevents.*) without the events
/// the earlier process wrote after the checkpoint: those of a step above `max_step`, and those at
/// `max_step` whose tag starts with `drop_prefix_at_max` (when not empty). Each file that loses
/// events is rewritten (atomically); returns them. std::runtime_error naming a file that cannot be
/// read or rewritten; a record whose length or checksum is wrong ends that file's records (a
/// write cut short by a kill).
std::vector<std::filesystem::path> trim_event_files(const std::filesystem::path& dir, std::int64_t max_step,
                                                    const std::string& drop_prefix_at_max);

/// One event's step and its first summary value's tag (empty for none): what trim_event_files
/// reads of a record.
struct EventHead {
  std::int64_t step = 0;
  std::string tag;
};
EventHead read_event_head(std::string_view event);

}  // namespace spa
