#pragma once
// A run's log.txt sink that opens the file only when told to. spa-cli train --resume logs while
// it checks the checkpoint (its configuration, its records); a resume refused there is a usage
// error, and a usage error writes nothing: its lines reach the console, never log.txt.

#include <spdlog/sinks/base_sink.h>

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace spa::cli {

class DeferredFileSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit DeferredFileSink(std::filesystem::path path);
  ~DeferredFileSink() override;

  /// Opens the file for appending and writes the lines kept so far; from then on every line
  /// goes straight to it. std::runtime_error (spdlog's) naming the file when it cannot be opened.
  void open();

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  struct File;
  std::filesystem::path path_;
  std::vector<std::string> pending_;  ///< formatted lines, before open()
  std::unique_ptr<File> file_;
};

}  // namespace spa::cli
