#pragma once
// Helpers every config struct uses: strict JSON reading (unknown keys are errors), validation
// messages that name the field, the value and what was expected, `--set key=value` overrides,
// and atomic file writes.

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <type_traits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace spa {

using Json = nlohmann::json;

/// Throws std::invalid_argument "invalid <field> = <value>: expected <expected>" unless ok.
template <class T>
void require(bool ok, std::string_view field, const T& value, std::string_view expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << "invalid " << field << " = " << value << ": expected " << expected;
  throw std::invalid_argument(msg.str());
}

/// A length or scale the formulas divide by: a finite number > 0 (else require() throws).
inline void require_positive(double value, std::string_view field) {
  require(std::isfinite(value) && value > 0.0, field, value, "a finite number > 0");
}

/// A gain: 0 switches its term off, a negative one would turn attraction into repulsion.
inline void require_non_negative(double value, std::string_view field) {
  require(std::isfinite(value) && value >= 0.0, field, value, "a finite number >= 0");
}

/// Reads the fields of one config section. A key in the JSON that no field() call names is an
/// error at finish(), so that a typo never silently leaves a default in place.
class ConfigReader {
 public:
  ConfigReader(const Json& j, std::string section);

  template <class T>
  ConfigReader& field(const char* key, T& out) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end()) return *this;
    if (!fits(*it, out))
      throw std::invalid_argument("invalid " + path(key) + " = " + it->dump() + ": expected " +
                                  type_name(out));
    try {
      out = it->template get<T>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument("invalid " + path(key) + " = " + it->dump() + ": expected " +
                                  type_name(out));
    }
    return *this;
  }

  /// A length that defaults to a rule of other fields: a number, or the string "auto" (nullopt).
  ConfigReader& auto_field(const char* key, std::optional<double>& out);
  /// An index that defaults to what another part declares: an integer, or "auto" (nullopt).
  ConfigReader& auto_field(const char* key, std::optional<int>& out);

  /// An enum stored as one of the given names.
  template <class E>
  ConfigReader& enum_field(const char* key, E& out,
                           std::initializer_list<std::pair<const char*, E>> names) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end()) return *this;
    std::string allowed;
    for (const auto& [name, value] : names) {
      if (it->is_string() && it->template get<std::string>() == name) {
        out = value;
        return *this;
      }
      allowed += allowed.empty() ? "" : " | ";
      allowed += name;
    }
    throw std::invalid_argument("invalid " + path(key) + " = " + it->dump() + ": expected one of " +
                                allowed);
  }

  /// A nested section, read by its own from_json.
  const Json* section(const char* key);

  /// Throws std::invalid_argument naming every key that no field() call read.
  void finish() const;

  std::string path(const char* key) const { return section_.empty() ? key : section_ + "." + key; }

 private:
  // checked before get<T>(): nlohmann converts a float to an integer with a plain cast, which
  // is undefined behaviour out of range, and would silently truncate 2.5 to 2
  template <class T>
  static bool fits(const Json& v, const T&) {
    if constexpr (std::is_same_v<T, bool>) {
      return v.is_boolean();
    } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
      if (v.is_number_unsigned()) return v.template get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<T>::max());
      if (!v.is_number_integer()) return false;
      const auto x = v.template get<std::int64_t>();
      return x >= std::int64_t(std::numeric_limits<T>::min()) && x <= std::int64_t(std::numeric_limits<T>::max());
    } else if constexpr (std::is_integral_v<T>) {
      if (v.is_number_unsigned()) return v.template get<std::uint64_t>() <= std::numeric_limits<T>::max();
      return v.is_number_integer() && v.template get<std::int64_t>() >= 0 &&
             std::uint64_t(v.template get<std::int64_t>()) <= std::numeric_limits<T>::max();
    } else if constexpr (std::is_floating_point_v<T>) {
      return v.is_number();
    } else if constexpr (std::is_same_v<T, std::string>) {
      return v.is_string();
    } else if constexpr (is_vector<T>::value) {
      if (!v.is_array()) return false;
      for (const auto& e : v)
        if (!fits(e, typename T::value_type{})) return false;
      return true;
    } else {
      return true;
    }
  }

  template <class T>
  struct is_vector : std::false_type {};
  template <class U>
  struct is_vector<std::vector<U>> : std::true_type {};

  template <class T>
  static const char* type_name(const T&) {
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) return "an integer in range";
    else if constexpr (std::is_integral_v<T>) return "a non-negative integer in range";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (is_vector<T>::value) return "an array of values of the field's element type";
    else return "a value of the field's type";
  }

  const Json& j_;
  std::string section_;
  std::set<std::string> seen_;
};

/// What auto_field() reads back: the number, or "auto" for nullopt.
inline Json auto_json(const std::optional<double>& v) { return v ? Json(*v) : Json("auto"); }
inline Json auto_json(const std::optional<int>& v) { return v ? Json(*v) : Json("auto"); }

/// Name of an enum value from the same table enum_field() reads.
template <class E>
const char* enum_name(E value, std::initializer_list<std::pair<const char*, E>> names) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "unknown";
}

/// Parses a JSON file. A missing or unreadable file, or bad JSON, throws std::invalid_argument
/// naming the path (these are user errors: the user named the file).
Json read_json_file(const std::filesystem::path& path);

/// Where two configuration documents differ, for a message: every key whose values differ
/// ("a.b" inside objects; arrays and other values compare whole), in key order, each as
/// "key = <was> <was_label>, <now> now", a key on one side only showing "(absent)" on the other.
std::vector<std::string> json_differences(const Json& was, const Json& now, const std::string& was_label);

/// Applies "a.b.c=value" to a JSON document. The key path must exist; the value is parsed as
/// JSON (so 1e-3, true, "text" work) or else taken as a string; its JSON type must match the
/// existing value's (an integer field takes only integers; a field holding "auto" takes a
/// number, and a number field takes "auto", which its reader then accepts or refuses).
/// Throws std::invalid_argument.
void apply_override(Json& root, std::string_view assignment);

/// Writes the file through a temporary beside it, flushed and renamed, so that a reader sees the
/// old content or the new one, never half of it. Throws std::runtime_error on I/O failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace spa
