#include <catch2/catch.hpp>

#include <string>

#include "learn/cpu_isa.hpp"

TEST_CASE("cpu isa: the build chosen is the best this CPU runs, and has a name", "[cpu_isa]") {
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kAvx512)) == "avx512");
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kAvx2)) == "avx2");
  CHECK(std::string(spa::cpu_isa_name(spa::CpuIsa::kBaseline)) == "baseline");
  const spa::CpuIsa isa = spa::cpu_isa();
  CHECK(isa == spa::cpu_isa());  // detected once
#if defined(__x86_64__)
  const bool avx512 = __builtin_cpu_supports("avx512f");
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  CHECK(isa == (avx512 ? spa::CpuIsa::kAvx512 : avx2 ? spa::CpuIsa::kAvx2 : spa::CpuIsa::kBaseline));
#endif
}
