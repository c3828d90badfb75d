#pragma once
// Text for the SVG figures (episode renders, charts): one escaping rule for every writer.

#include <string>
#include <string_view>

namespace spa {

/// `text` with & < > " ' replaced by their XML entities, safe in element text and attributes.
std::string xml_escape(std::string_view text);

}  // namespace spa
