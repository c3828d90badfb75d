#include "spa/core/run_paths.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "spa/core/run_dir.hpp"
#include "spa/core/run_lock.hpp"

namespace spa {

namespace fs = std::filesystem;

std::string printable(std::string_view value) {
  std::string out;
  for (const char ch : value) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\0') out += "\\0";
    else if (c == '\\') out += "\\\\";
    else if (c < 0x20 || c >= 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    } else {
      out += ch;
    }
  }
  return out;
}

void validate_run_name(std::string_view name, std::string_view what) {
  const auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  };
  const bool ok = !name.empty() && name.size() <= kMaxRunNameLength && name != "." && name != ".." &&
                  std::all_of(name.begin(), name.end(), allowed);
  if (!ok)
    throw std::invalid_argument("invalid " + std::string(what) + " = '" + printable(name) + "' (" +
                                std::to_string(name.size()) +
                                " bytes): expected a run name, one path component of letters, digits, '.', "
                                "'_' and '-', not '.' or '..', 1 to " +
                                std::to_string(kMaxRunNameLength) + " characters");
}

void validate_user_path(std::string_view value, std::string_view what) {
  if (value.empty()) throw std::invalid_argument("invalid " + std::string(what) + " = '': expected a path");
  if (value.find('\0') != std::string_view::npos)
    throw std::invalid_argument("invalid " + std::string(what) + " = '" + printable(value) +
                                "': expected a path without a NUL byte");
}

namespace {

/// NAME or NAME.tmp.PID (write_file_atomic's and the checkpoint writer's temporaries).
bool is_file_or_temporary(const std::string& entry, const std::string& name) {
  if (entry == name) return true;
  const std::string prefix = name + ".tmp.";
  if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(entry.begin() + static_cast<std::ptrdiff_t>(prefix.size()), entry.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

bool is_any_of(const std::string& entry, std::initializer_list<const char*> names) {
  return std::any_of(names.begin(), names.end(), [&](const char* n) { return is_file_or_temporary(entry, n); });
}

/// latest.ckpt, or a periodic <kind>_<digits>.ckpt (training_run.cpp's names), or a temporary.
bool is_checkpoint_name(const std::string& entry) {
  std::string base = entry;
  const auto tmp = entry.find(".ckpt.tmp.");
  if (tmp != std::string::npos) {
    if (!is_file_or_temporary(entry, entry.substr(0, tmp + 5))) return false;
    base = entry.substr(0, tmp + 5);
  }
  if (base == "latest.ckpt") return true;
  const auto us = base.rfind('_');
  if (us == std::string::npos || us == 0 || base.size() < 5 || base.compare(base.size() - 5, 5, ".ckpt") != 0)
    return false;
  const std::string kind = base.substr(0, us), digits = base.substr(us + 1, base.size() - 5 - us - 1);
  return !digits.empty() && std::all_of(kind.begin(), kind.end(), [](char c) { return c >= 'a' && c <= 'z'; }) &&
         std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// Adds to `out` (prefixed by `rel`) what in `dir` is not a file `known` accepts; false when some
/// entry is not a plain file (a link, a folder, a device).
void foreign_files(const fs::path& dir, const std::string& rel, bool (*known)(const std::string&),
                   std::vector<std::string>& out) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const auto st = e.symlink_status();
    if (fs::is_directory(st)) out.push_back(rel + name + "/");
    else if (!fs::is_regular_file(st) || !known(name)) out.push_back(rel + name);
  }
}

bool is_evaluation_file(const std::string& n) { return is_any_of(n, {"metrics.json", "episodes.csv"}); }
bool is_metrics_file(const std::string& n) { return is_any_of(n, {"train.csv", "eval.csv"}); }
/// TensorBoard's event files (core/event_file.hpp), and their rewrite's temporary
bool is_event_file(const std::string& n) { return n.rfind("events.out.tfevents.", 0) == 0; }

/// A folder holding only an evaluation's files (what `evaluate --out` writes).
bool is_evaluation_dir(const fs::path& dir) {
  std::vector<std::string> foreign;
  foreign_files(dir, "", is_evaluation_file, foreign);
  return foreign.empty();
}

}  // namespace

std::string list_entries(const std::vector<std::string>& entries, std::size_t most) {
  std::string s;
  for (std::size_t k = 0; k < entries.size() && k < most; ++k) s += (k ? ", " : "") + printable(entries[k]);
  if (entries.size() > most) s += " and " + std::to_string(entries.size() - most) + " more";
  return s;
}

std::vector<std::string> foreign_run_entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const auto st = e.symlink_status();
    if (fs::is_symlink(st)) {
      out.push_back(name);
    } else if (fs::is_directory(st)) {
      if (name == "metrics") foreign_files(e.path(), name + "/", is_metrics_file, out);
      else if (name == "checkpoints") foreign_files(e.path(), name + "/", is_checkpoint_name, out);
      else if (name == "tb") foreign_files(e.path(), name + "/", is_event_file, out);
      else if (!is_evaluation_dir(e.path())) out.push_back(name + "/");
    } else if (!fs::is_regular_file(st) ||
               !is_any_of(name, {"config.json", "command.txt", "log.txt", "pack.json", RunLock::kFileName,
                                 "results.json"})) {
      out.push_back(name);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool is_run_config(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("env") && j.contains("learner") && j.contains("train");
}

void require_replaceable_run(const fs::path& dir, std::string_view what) {
  const std::string head = std::string(what) + ": '" + printable(dir.string()) + "' ";
  const auto st = fs::symlink_status(dir);
  if (fs::is_symlink(st))
    throw std::invalid_argument(head + "is a link, not a run directory spa-cli made; nothing was replaced");
  if (!fs::is_directory(st))
    throw std::invalid_argument(head + "exists and is not a directory; nothing was replaced");
  const std::vector<std::string> foreign = foreign_run_entries(dir);
  if (!foreign.empty())
    throw std::invalid_argument(head + "is not a run directory spa-cli made: it holds " + list_entries(foreign) +
                                ", which no run writes; nothing was replaced (choose another name, or "
                                "move those away yourself)");
  if (fs::exists(RunDir(dir).config())) {
    if (!is_run_config(RunDir(dir).config()))
      throw std::invalid_argument(head + "is not a run directory spa-cli made: its config.json is not a run's "
                                  "(a JSON object with env, learner and train); nothing was replaced");
    return;
  }
  // no config.json: replaceable only when nothing but the lock and temporaries is there (a run
  // killed before its config was written); a lone train.csv may be anybody's
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != RunLock::kFileName && name.find(".tmp.") == std::string::npos)
      throw std::invalid_argument(head + "has no config.json, so it is not a run directory spa-cli made (it "
                                  "holds " + name + "); nothing was replaced");
  }
}

void remove_run_files(const fs::path& dir) {
  const std::vector<std::string> foreign = foreign_run_entries(dir);
  const auto is_foreign = [&](const std::string& rel) {
    return std::binary_search(foreign.begin(), foreign.end(), rel);
  };
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == RunLock::kFileName || is_foreign(name) || is_foreign(name + "/")) continue;
    if (fs::is_directory(e.symlink_status())) {
      // metrics/, checkpoints/ and tb/ are cleared file by file, so that a file put there meanwhile stays
      for (const auto& f : fs::directory_iterator(e.path()))
        if (!is_foreign(name + "/" + f.path().filename().string()) && !is_foreign(name + "/" + f.path().filename().string() + "/"))
          fs::remove(f.path());
      std::error_code ec;
      fs::remove(e.path(), ec);  // fails (and stays) only when something foreign is left in it
    } else {
      fs::remove(e.path());
    }
  }
}

void require_replaceable_evaluation(const fs::path& dir, const std::vector<std::string>& files) {
  for (const auto& f : files) {
    const fs::path p = dir / f;
    const auto st = fs::symlink_status(p);
    if (!fs::exists(st)) continue;
    const std::string head = "--force: '" + printable(p.string()) + "' ";
    if (!fs::is_regular_file(st))
      throw std::invalid_argument(head + "is not a file an evaluation wrote (a folder or a link); nothing written");
    bool ours = false;
    std::ifstream in(p);
    if (f == "metrics.json") {
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      ours = j.is_object() && j.contains("policy") && j.contains("metrics");
    } else if (f == "episodes.csv") {
      std::string line;
      ours = static_cast<bool>(std::getline(in, line)) && line.rfind("seed,", 0) == 0;
    }
    if (!ours)
      throw std::invalid_argument(head + "was not written by an evaluation, so --force does not replace it; "
                                  "choose another --out");
  }
}

}  // namespace spa
