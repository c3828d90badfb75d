#pragma once
// The layout of a training run's directory, named in one place, and the two kinds of file the
// trainer writes row by row:
//   config.json         the resolved experiment (spa-cli writes it before training)
//   command.txt, log.txt  the spa-cli command line that made the run, and its log
//   pack.json           a pack's members (runs trained side by side in one process)
//   .lock               the advisory lock of the process working on the run (run_lock.hpp)
//   metrics/train.csv   one row per training episode
//   metrics/eval.csv    one row per periodic evaluation
//   checkpoints/        latest.ckpt (complete: resumable) and periodic policy snapshots
//   results.json        the final summary
// Writes that fail (a full or read-only disk) throw std::runtime_error naming the file and the
// system's reason, so a run stops instead of going on with a silently short metrics file.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace spa {

struct RunDir {
  std::filesystem::path root;

  explicit RunDir(std::filesystem::path dir) : root(std::move(dir)) {}
  std::filesystem::path config() const { return root / "config.json"; }
  std::filesystem::path command() const { return root / "command.txt"; }
  std::filesystem::path log() const { return root / "log.txt"; }
  std::filesystem::path pack() const { return root / "pack.json"; }
  std::filesystem::path metrics() const { return root / "metrics"; }
  std::filesystem::path train_csv() const { return metrics() / "train.csv"; }
  std::filesystem::path eval_csv() const { return metrics() / "eval.csv"; }
  std::filesystem::path checkpoints() const { return root / "checkpoints"; }
  std::filesystem::path checkpoint(const std::string& file) const { return checkpoints() / file; }
  std::filesystem::path latest_checkpoint() const { return checkpoint("latest.ckpt"); }
  std::filesystem::path results() const { return root / "results.json"; }
};

/// Removes the temporary files of writers that are gone from the run directory, its checkpoints/
/// and metrics/: "<file>.tmp.<pid>", which write_file_atomic and CheckpointWriter rename into
/// place, left behind when <pid> was killed mid-write (a SIGKILL, a preemption). A file whose pid
/// is this process's or still runs is kept. Returns the files removed. For the holder of the
/// run's lock (RunLock), which no other writer of the run can be.
std::vector<std::filesystem::path> remove_stale_temporaries(const RunDir& run);

/// How the metrics files (train.csv, eval.csv) write a number: `significant` digits of "%g" (9
/// round-trips a float, enough for metrics and short rows), non-finite values as "nan".
std::string format_number(double v, int significant = 9);
/// The shortest text that reads back as exactly v (a sweep's aggregate.csv); empty when v is not
/// finite (a missing value there).
std::string format_exact(double v);

/// One CSV line's fields, split at commas (a trailing comma gives a last, empty field), each
/// trimmed of blanks and double quotes. The run files quote nothing; the trim forgives hand edits.
std::vector<std::string> split_csv_line(const std::string& line);

/// A CSV file's non-blank lines split into fields: the first is the header.
struct CsvTable {
  struct Row {
    int line = 0;  ///< 1-based line number in the file
    std::vector<std::string> fields;
  };
  std::vector<std::string> header;  ///< empty for an empty file
  std::string header_text;          ///< the header line as written
  std::vector<Row> rows;
};
/// std::invalid_argument naming the file when it cannot be read.
CsvTable read_csv_table(const std::filesystem::path& path);

/// A metrics CSV written a row at a time and flushed after every row, so that a checkpoint can
/// record its length and a resumed run cut it back to exactly that.
class CsvAppender {
 public:
  /// keep_bytes < 0: creates `path` holding `header`. keep_bytes >= 0 (resuming): the file must
  /// hold at least that many bytes; it is cut to them and appended to (std::invalid_argument
  /// when it is shorter). I/O failures throw std::runtime_error naming the file and errno.
  CsvAppender(std::filesystem::path path, std::string_view header, std::int64_t keep_bytes);
  ~CsvAppender();
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;

  /// Writes `row` (ending in '\n') and flushes.
  void append(std::string_view row);
  /// The file's length: every row appended so far is in it.
  std::int64_t bytes() const { return bytes_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void write(std::string_view text);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::int64_t bytes_ = 0;
};

}  // namespace spa
