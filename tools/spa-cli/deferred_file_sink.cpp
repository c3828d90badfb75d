#include "deferred_file_sink.hpp"

#include <spdlog/details/file_helper.h>

namespace spa::cli {

struct DeferredFileSink::File {
  spdlog::details::file_helper helper;
};

DeferredFileSink::DeferredFileSink(std::filesystem::path path) : path_(std::move(path)) {}

DeferredFileSink::~DeferredFileSink() = default;

void DeferredFileSink::open() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_) return;
  auto file = std::make_unique<File>();
  file->helper.open(path_.string(), /*truncate=*/false);
  for (const auto& line : pending_) {
    spdlog::memory_buf_t buf;
    buf.append(line.data(), line.data() + line.size());
    file->helper.write(buf);
  }
  pending_.clear();
  file->helper.flush();
  file_ = std::move(file);
}

void DeferredFileSink::sink_it_(const spdlog::details::log_msg& msg) {
  spdlog::memory_buf_t formatted;
  formatter_->format(msg, formatted);
  if (file_) file_->helper.write(formatted);
  else pending_.emplace_back(formatted.data(), formatted.size());
}

void DeferredFileSink::flush_() {
  if (file_) file_->helper.flush();
}

}  // namespace spa::cli
