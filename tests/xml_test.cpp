#include <catch2/catch.hpp>

#include "spa/core/xml.hpp"

TEST_CASE("xml_escape replaces the five special characters and nothing else") {
  CHECK(spa::xml_escape("a < b & c > \"d\" 'e'") ==
        "a &lt; b &amp; c &gt; &quot;d&quot; &apos;e&apos;");
  CHECK(spa::xml_escape("spa-marl (n = 3), seed 5: 37 steps") == "spa-marl (n = 3), seed 5: 37 steps");
  CHECK(spa::xml_escape("").empty());
}
