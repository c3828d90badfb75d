#include "spa/core/config_fields.hpp"

namespace spa {

namespace {

// a table cell: pipes escaped, so that a help text with one does not split the row
std::string cell(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') out += "\\|";
    else out += ch;
  }
  return out;
}

}  // namespace

std::string field_table_markdown(const std::vector<FieldRow>& rows) {
  std::string t = "| field | default | unit | allowed | meaning |\n|---|---|---|---|---|\n";
  for (const auto& r : rows)
    t += "| `" + r.name + "` | `" + cell(r.value) + "` | " + cell(r.unit) + " | " + cell(r.expected) + " | " +
         cell(r.help) + " |\n";
  return t;
}

}  // namespace spa
