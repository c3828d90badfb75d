#include "spa/nn/cpu_isa.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace spa {

namespace {

constexpr CpuIsa kAll[] = {CpuIsa::kAvx512, CpuIsa::kAvx2, CpuIsa::kBaseline};

// the builds this CPU runs, best first: "avx2, baseline"
std::string builds_this_cpu_runs() {
  std::string out;
  for (CpuIsa isa : kAll)
    if (cpu_has(isa)) out += std::string(out.empty() ? "" : ", ") + cpu_isa_name(isa);
  return out;
}

}  // namespace

bool cpu_has(CpuIsa isa) {
#if defined(__x86_64__) || defined(__i386__)
  switch (isa) {
    case CpuIsa::kAvx512: return __builtin_cpu_supports("avx512f");
    case CpuIsa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case CpuIsa::kBaseline: return true;
  }
#endif
  return isa == CpuIsa::kBaseline;
}

CpuIsa choose_cpu_isa(const char* spa_isa) {
  if (!spa_isa || !*spa_isa) return cpu_has(CpuIsa::kAvx512) ? CpuIsa::kAvx512
                                    : cpu_has(CpuIsa::kAvx2) ? CpuIsa::kAvx2
                                                             : CpuIsa::kBaseline;
  for (CpuIsa isa : kAll) {
    if (std::string(spa_isa) != cpu_isa_name(isa)) continue;
    if (!cpu_has(isa))
      throw std::invalid_argument("SPA_ISA = '" + std::string(spa_isa) + "': this CPU lacks " +
                                  (isa == CpuIsa::kAvx512 ? "AVX-512F" : "AVX2 or FMA") +
                                  "; it runs " + builds_this_cpu_runs());
    return isa;
  }
  throw std::invalid_argument("invalid SPA_ISA = '" + std::string(spa_isa) +
                              "': expected avx512, avx2 or baseline (this CPU runs " +
                              builds_this_cpu_runs() + "), or unset for the best of them");
}

CpuIsa cpu_isa() {
  static const CpuIsa chosen = choose_cpu_isa(std::getenv("SPA_ISA"));
  return chosen;
}

std::string cpu_isa_summary() {
  const char* forced = std::getenv("SPA_ISA");
  return std::string(cpu_isa_name(cpu_isa())) +
         (forced && *forced ? " (SPA_ISA)" : " (the best this CPU runs)");
}

const char* cpu_isa_name(CpuIsa isa) {
  switch (isa) {
    case CpuIsa::kAvx512: return "avx512";
    case CpuIsa::kAvx2: return "avx2";
    case CpuIsa::kBaseline: break;
  }
  return "baseline";
}

}  // namespace spa
