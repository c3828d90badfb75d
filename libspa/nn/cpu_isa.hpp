#pragma once
// Which build of our kernels (small_gemm.hpp, fast_math.hpp) runs: AVX-512, AVX2 with FMA, or
// the baseline x86-64 one. Every build gives the same bits (small_gemm.hpp says how), so the
// choice changes speed only; SPA_ISA=avx512|avx2|baseline forces one, so that one machine can
// run, time and compare every build it has. No torch in this header.

#include <string>

namespace spa {

enum class CpuIsa { kAvx512, kAvx2, kBaseline };

/// The build our kernels run: the one SPA_ISA names where it is set, else the best this CPU
/// has. Chosen once, at the first call; std::invalid_argument (naming SPA_ISA, its value and
/// the choices) where SPA_ISA names no build or one this CPU cannot run.
CpuIsa cpu_isa();

/// What cpu_isa() chooses when SPA_ISA holds `spa_isa` (nullptr or "": unset).
CpuIsa choose_cpu_isa(const char* spa_isa);

/// Whether this CPU has the instructions of `isa`'s build (whatever SPA_ISA says).
bool cpu_has(CpuIsa isa);

/// "avx512", "avx2" or "baseline": the names SPA_ISA takes.
const char* cpu_isa_name(CpuIsa isa);

/// cpu_isa() and why, for logs: "avx2 (SPA_ISA)" or "avx2 (the best this CPU runs)".
std::string cpu_isa_summary();

}  // namespace spa
