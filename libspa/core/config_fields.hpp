#pragma once
// A config section's fields declared once. Each section lists its fields in one function, a
// specialisation of FieldList in the section's .cpp,
//
//   template <> struct FieldList<FlockingConfig> {
//     template <class C, class Visit> static void visit(C& c, Visit&& visit) {
//       visit(Field{"dt", "steps", "time step", kPositive}, c.dt);
//       visit(Field{"action_mode", "", "how an action sets the force", kAnyValue},
//             enum_ref(c.action_mode, kActionModeNames));
//       ...
//     }
//   };
//
// (C is the section or const the section), and the templates here derive from it what each
// section otherwise spelled by hand: its JSON out (write_fields) and in (read_fields, strict),
// the check of each value alone (check_fields; checks across fields stay in validate()), and
// the rows of the reference table (field_rows: spa-cli config --fields, docs/config.md). A field
// added to the list is written, read, checked and documented; one left out is none of these.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "spa/core/config_io.hpp"

namespace spa {

/// The check of one value alone: ok(value) or the message "invalid <section.key> = <value>:
/// expected <expected>". ok == nullptr: any value of the field's type.
struct FieldCheck {
  bool (*ok)(double) = nullptr;
  const char* expected = "";
};

/// One field as the documents, messages and reference table name it.
struct Field {
  const char* key;   ///< the JSON key in its section
  const char* unit;  ///< "units", "px", "steps", ... ; "" where it has none
  const char* help;  ///< one line for the reference table
  FieldCheck check;  ///< what a value alone must satisfy
};

// the checks most fields share, with the wording the messages have always had
inline constexpr FieldCheck kAnyValue{};
inline constexpr FieldCheck kPositive{[](double x) { return std::isfinite(x) && x > 0.0; }, "a finite number > 0"};
inline constexpr FieldCheck kNonNegative{[](double x) { return std::isfinite(x) && x >= 0.0; },
                                         "a finite number >= 0"};

/// An enum field: a reference to the value and the names it is read and written by.
template <class E>
struct EnumRef {
  E& value;
  std::initializer_list<std::pair<const char*, std::remove_const_t<E>>> names;
};
template <class E>
EnumRef<E> enum_ref(E& value, std::initializer_list<std::pair<const char*, std::remove_const_t<E>>> names) {
  return {value, names};
}

/// The field list of a config section: specialised once, in the section's own .cpp (a class
/// template's specialisations are distinct entities, so the lists of different sections never
/// collide at link time).
template <class Config>
struct FieldList;

/// One row of the reference table.
struct FieldRow {
  std::string name;      ///< "section.key"
  std::string value;     ///< the default, as JSON
  std::string unit;
  std::string expected;  ///< the check's wording; "" where any value of the type goes
  std::string help;
};

namespace detail {

template <class T>
Json field_json(const T& v) {
  return Json(v);
}
inline Json field_json(const std::optional<double>& v) { return auto_json(v); }
inline Json field_json(const std::optional<int>& v) { return auto_json(v); }
template <class E>
Json field_json(const EnumRef<E>& e) {
  return Json(enum_name(e.value, e.names));
}

template <class T>
void read_field(ConfigReader& r, const char* key, T& v) {
  r.field(key, v);
}
inline void read_field(ConfigReader& r, const char* key, std::optional<double>& v) { r.auto_field(key, v); }
inline void read_field(ConfigReader& r, const char* key, std::optional<int>& v) { r.auto_field(key, v); }
// the visitors bind the EnumRef a field list makes as a non-const lvalue: this overload, being
// more specialised than T&, is the one chosen
template <class E>
void read_field(ConfigReader& r, const char* key, EnumRef<E>& e) {
  r.enum_field(key, e.value, e.names);
}

template <class T>
void check_field(const std::string& section, const Field& f, const T& v) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (f.check.ok) require(f.check.ok(static_cast<double>(v)), section + "." + f.key, v, f.check.expected);
  } else {
    (void)section, (void)f, (void)v;
  }
}
template <class T>
void check_field(const std::string& section, const Field& f, const std::optional<T>& v) {
  if (v) check_field(section, f, *v);  // "auto" is checked once resolved
}

}  // namespace detail

/// j = every field of c, by key ("auto" for an unset auto field, enums by name).
template <class C>
void write_fields(const C& c, Json& j) {
  j = Json::object();
  FieldList<std::remove_const_t<C>>::visit(c, [&j](const Field& f, const auto& v) { j[f.key] = detail::field_json(v); });
}

/// Reads the keys of `j` present into c (the others keep their values); a key no field has, or
/// a value of the wrong type, throws std::invalid_argument naming "section.key".
template <class C>
void read_fields(const Json& j, C& c, const char* section) {
  ConfigReader r(j, section);
  FieldList<std::remove_const_t<C>>::visit(c, [&r](const Field& f, auto&& v) { detail::read_field(r, f.key, v); });
  r.finish();
}

/// Each field's own check (Field::check), in declaration order; the first that fails throws
/// std::invalid_argument "invalid section.key = value: expected ...".
template <class C>
void check_fields(const C& c, const char* section) {
  const std::string s = section;
  FieldList<std::remove_const_t<C>>::visit(c, [&s](const Field& f, const auto& v) { detail::check_field(s, f, v); });
}

/// The reference table's rows of a section, with c's values as the defaults.
template <class C>
std::vector<FieldRow> field_rows(const C& c, const char* section) {
  std::vector<FieldRow> rows;
  FieldList<std::remove_const_t<C>>::visit(c, [&](const Field& f, const auto& v) {
    rows.push_back({std::string(section) + "." + f.key, detail::field_json(v).dump(), f.unit, f.check.expected, f.help});
  });
  return rows;
}

/// The rows as a Markdown table: field, default, unit, allowed values, meaning.
std::string field_table_markdown(const std::vector<FieldRow>& rows);

}  // namespace spa
