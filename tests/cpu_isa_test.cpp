#include <catch2/catch.hpp>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "spa/nn/cpu_isa.hpp"

namespace {

// the message choose_cpu_isa throws for `value`
std::string refusal(const char* value) {
  try {
    spa::choose_cpu_isa(value);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("cpu isa: names, and the build chosen without SPA_ISA is the best this CPU runs", "[cpu_isa]") {
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kAvx512)) == "avx512");
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kAvx2)) == "avx2");
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kBaseline)) == "baseline");
  CHECK(spa::cpu_has(spa::CpuIsa::kBaseline));
#if defined(__x86_64__)
  const bool avx512 = __builtin_cpu_supports("avx512f");
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  CHECK(spa::cpu_has(spa::CpuIsa::kAvx512) == avx512);
  CHECK(spa::cpu_has(spa::CpuIsa::kAvx2) == avx2);
  const auto best = avx512 ? spa::CpuIsa::kAvx512 : avx2 ? spa::CpuIsa::kAvx2 : spa::CpuIsa::kBaseline;
  CHECK(spa::choose_cpu_isa(nullptr) == best);
  CHECK(spa::choose_cpu_isa("") == best);
#endif
  // the process's own choice: SPA_ISA's where set (ctest runs this unset), fixed once made
  const char* forced = std::getenv("SPA_ISA");
  CHECK(spa::cpu_isa() == spa::choose_cpu_isa(forced));
  CHECK(spa::cpu_isa() == spa::cpu_isa());
}

TEST_CASE("cpu isa: SPA_ISA forces any build this CPU has, and refuses the others by name", "[cpu_isa]") {
  for (auto isa : {spa::CpuIsa::kAvx512, spa::CpuIsa::kAvx2, spa::CpuIsa::kBaseline}) {
    const char* name = spa::cpu_isa_name(isa);
    INFO("SPA_ISA=" << name);
    if (spa::cpu_has(isa)) {
      CHECK(spa::choose_cpu_isa(name) == isa);
      continue;
    }
    // what the CPU lacks, and what it runs instead
    const std::string message = refusal(name);
    CHECK_THAT(message, Catch::Contains(std::string("SPA_ISA = '") + name + "': this CPU lacks"));
    CHECK_THAT(message, Catch::Contains("it runs"));
    CHECK_THAT(message, Catch::Contains("baseline"));
  }
  for (const char* bad : {"avx3", "AVX2", "sse2", " avx2"}) {
    const std::string message = refusal(bad);
    INFO("SPA_ISA=" << bad);
    CHECK_THAT(message, Catch::Contains(std::string("invalid SPA_ISA = '") + bad + "'"));
    CHECK_THAT(message, Catch::Contains("expected avx512, avx2 or baseline"));
  }
}
