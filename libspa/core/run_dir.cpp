#include "spa/core/run_dir.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <signal.h>
#include <unistd.h>

namespace spa {

namespace {

/// The pid of "<file>.tmp.<pid>", or 0 when `name` is not such a name.
long temporary_writer(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return 0;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stol(digits);
}

bool process_runs(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

}  // namespace

std::vector<std::filesystem::path> remove_stale_temporaries(const RunDir& run) {
  std::vector<std::filesystem::path> removed;
  for (const auto& dir : {run.root, run.checkpoints(), run.metrics()}) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      const long pid = temporary_writer(entry.path().filename().string());
      if (pid <= 0 || pid == static_cast<long>(::getpid()) || process_runs(pid)) continue;
      if (!entry.is_regular_file(ec)) continue;
      if (std::filesystem::remove(entry.path(), ec)) removed.push_back(entry.path());
    }
  }
  return removed;
}

std::string format_number(double v, int significant) {
  if (!std::isfinite(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

std::string format_exact(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }

std::vector<std::string> split_csv_line(const std::string& line) {
  const auto trim = [](const std::string& f) {
    const auto b = f.find_first_not_of(" \t\r\"");
    if (b == std::string::npos) return std::string();
    return f.substr(b, f.find_last_not_of(" \t\r\"") - b + 1);
  };
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

CsvTable read_csv_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read '" + path.string() + "'");
  CsvTable t;
  std::string line;
  bool header = true;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (header) {
      t.header = split_csv_line(line);
      t.header_text = line;
      header = false;
    } else {
      t.rows.push_back({n, split_csv_line(line)});
    }
  }
  return t;
}

CsvAppender::CsvAppender(std::filesystem::path path, std::string_view header,
                         std::int64_t keep_bytes)
    : path_(std::move(path)) {
  if (keep_bytes >= 0) {
    std::error_code ec;
    const auto size = std::filesystem::exists(path_) ? std::filesystem::file_size(path_, ec) : 0;
    if (ec)
      throw std::runtime_error("cannot resume: cannot read the size of '" + path_.string() + "': " +
                               ec.message());
    if (static_cast<std::int64_t>(size) < keep_bytes)
      throw std::invalid_argument("cannot resume: '" + path_.string() + "' has " +
                                  std::to_string(size) + " bytes, the checkpoint expects at least " +
                                  std::to_string(keep_bytes));
    std::filesystem::resize_file(path_, static_cast<std::uintmax_t>(keep_bytes), ec);
    if (ec)
      throw std::runtime_error("cannot cut '" + path_.string() + "' back to " +
                               std::to_string(keep_bytes) + " bytes: " + ec.message());
    file_ = std::fopen(path_.c_str(), "ab");
    bytes_ = keep_bytes;
  } else {
    file_ = std::fopen(path_.c_str(), "wb");
  }
  if (!file_) throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
  if (keep_bytes < 0) write(header);
}

CsvAppender::~CsvAppender() {
  if (file_) std::fclose(file_);
}

void CsvAppender::append(std::string_view row) { write(row); }

void CsvAppender::write(std::string_view text) {
  if (!file_)
    throw std::runtime_error("cannot write '" + path_.string() + "': closed after a failed write");
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0) {
    const int err = errno;
    // what reached the file is unknown: later rows would be misplaced, so nothing more is written
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("cannot write '" + path_.string() + "': " +
                             (err ? std::strerror(err) : "write failed"));
  }
  bytes_ += static_cast<std::int64_t>(text.size());
}

}  // namespace spa
