#include "spa/core/config_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace spa {

ConfigReader::ConfigReader(const Json& j, std::string section) : j_(j), section_(std::move(section)) {
  if (!j_.is_object())
    throw std::invalid_argument("invalid " + (section_.empty() ? std::string("config") : section_) +
                                " = " + j_.dump() + ": expected a JSON object");
}

ConfigReader& ConfigReader::auto_field(const char* key, std::optional<double>& out) {
  seen_.insert(key);
  auto it = j_.find(key);
  if (it == j_.end()) return *this;
  if (it->is_string() && it->get<std::string>() == "auto") {
    out.reset();
  } else if (it->is_number()) {
    out = it->get<double>();
  } else {
    throw std::invalid_argument("invalid " + path(key) + " = " + it->dump() +
                                ": expected a number or \"auto\"");
  }
  return *this;
}

ConfigReader& ConfigReader::auto_field(const char* key, std::optional<int>& out) {
  seen_.insert(key);
  auto it = j_.find(key);
  if (it == j_.end()) return *this;
  if (it->is_string() && it->get<std::string>() == "auto") {
    out.reset();
  } else if (it->is_number_integer()) {
    out = it->get<int>();
  } else {
    throw std::invalid_argument("invalid " + path(key) + " = " + it->dump() +
                                ": expected an integer or \"auto\"");
  }
  return *this;
}

const Json* ConfigReader::section(const char* key) {
  seen_.insert(key);
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

void ConfigReader::finish() const {
  std::string unknown;
  for (const auto& item : j_.items()) {
    if (seen_.count(item.key())) continue;
    unknown += unknown.empty() ? "" : ", ";
    unknown += path(item.key().c_str());
  }
  if (!unknown.empty())
    throw std::invalid_argument("unknown config key(s): " + unknown +
                                " (see `spa-cli config --print-defaults` for the valid keys)");
}

namespace {

void collect_differences(const Json* was, const Json* now, const std::string& key,
                         const std::string& was_label, std::vector<std::string>& out) {
  if (was && now && was->is_object() && now->is_object()) {
    // both sides' keys in one sorted walk (nlohmann::json objects iterate in key order)
    auto a = was->begin(), b = now->begin();
    while (a != was->end() || b != now->end()) {
      const bool take_a = b == now->end() || (a != was->end() && a.key() <= b.key());
      const bool take_b = a == was->end() || (b != now->end() && b.key() <= a.key());
      const std::string& name = take_a ? a.key() : b.key();
      collect_differences(take_a ? &*a : nullptr, take_b ? &*b : nullptr,
                          key.empty() ? name : key + "." + name, was_label, out);
      if (take_a) ++a;
      if (take_b) ++b;
    }
    return;
  }
  if (was && now && *was == *now) return;
  out.push_back(key + " = " + (was ? was->dump() : "(absent)") + " " + was_label + ", " +
                (now ? now->dump() : "(absent)") + " now");
}

}  // namespace

std::vector<std::string> json_differences(const Json& was, const Json& now, const std::string& was_label) {
  std::vector<std::string> out;
  collect_differences(&was, &now, "", was_label, out);
  return out;
}

Json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read '" + path.string() + "': " + std::strerror(errno));
  try {
    return Json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument("'" + path.string() + "' is not valid JSON: " + e.what());
  }
}

static const char* json_kind(const Json& j) {
  if (j.is_boolean()) return "a boolean";
  if (j.is_number_integer()) return "an integer";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}

void apply_override(Json& root, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw std::invalid_argument("invalid --set '" + std::string(assignment) +
                                "': expected key=value, e.g. learner.gamma=0.99");
  const std::string key(assignment.substr(0, eq));
  const std::string text(assignment.substr(eq + 1));

  Json* node = &root;
  std::string walked;
  for (std::size_t start = 0; start <= key.size();) {
    const auto dot = std::min(key.find('.', start), key.size());
    const std::string part = key.substr(start, dot - start);
    walked += (walked.empty() ? "" : ".") + part;
    if (!node->is_object() || !node->contains(part))
      throw std::invalid_argument("invalid --set " + key + ": no config key '" + walked +
                                  "' (see `spa-cli config --print-defaults`)");
    node = &(*node)[part];
    start = dot + 1;
  }
  if (node->is_object())
    throw std::invalid_argument("invalid --set " + key + ": it is a section; set one of its keys");

  Json value;
  try {
    value = Json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    value = text;
  }
  // an integer is a valid number, and a float that is a whole number is not a valid integer
  const bool compatible = (node->is_number_integer() && value.is_number_integer()) ||
                          (node->is_number_float() && value.is_number()) ||
                          (node->is_boolean() && value.is_boolean()) ||
                          (node->is_string() && value.is_string()) ||
                          (node->is_array() && value.is_array()) ||
                          // a length with an n-dependent default, or an index another part
                          // declares (ConfigReader::auto_field)
                          (*node == "auto" && value.is_number()) ||
                          (node->is_number() && value == "auto");
  if (!compatible)
    throw std::invalid_argument("invalid --set " + key + " = " + text + ": expected " +
                                json_kind(*node));
  *node = value;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write '" + tmp.string() + "': " + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int err = errno;
  std::fclose(f);
  if (!ok) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write '" + tmp.string() + "': " + std::strerror(err));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                             "': " + ec.message());
  }
}

}  // namespace spa
