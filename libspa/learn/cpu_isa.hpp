#pragma once
// Which build of our kernels (small_gemm.hpp, fast_math.hpp) this CPU runs: AVX-512, AVX2 with
// FMA, or the baseline x86-64 one. Detected once, at the first call. No torch in this header.

namespace spa {

enum class CpuIsa { kAvx512, kAvx2, kBaseline };

/// The best build this CPU can run.
CpuIsa cpu_isa();

/// "avx512", "avx2" or "baseline".
const char* cpu_isa_name(CpuIsa isa);

}  // namespace spa
