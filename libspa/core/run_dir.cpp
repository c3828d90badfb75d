#include "core/run_dir.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace spa {

std::string format_number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

CsvAppender::CsvAppender(std::filesystem::path path, std::string_view header,
                         std::int64_t keep_bytes)
    : path_(std::move(path)) {
  if (keep_bytes >= 0) {
    std::error_code ec;
    const auto size = std::filesystem::exists(path_) ? std::filesystem::file_size(path_, ec) : 0;
    if (ec || static_cast<std::int64_t>(size) < keep_bytes)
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
