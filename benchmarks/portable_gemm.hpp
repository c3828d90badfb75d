#pragma once
// The library's portable small_gemm (libspa/nn/small_gemm_portable.hpp) compiled with FMA, for
// learn_benchmark: what a compiler makes of the plain C++ kernel where FMA is a base instruction,
// as on AArch64. The library's own portable build is for x86-64 CPUs without FMA, where each fma
// is emulated; these two are never called by the library. Both are portable_gemm_fma.cpp.

#include <type_traits>

#include "spa/nn/small_gemm.hpp"

namespace spa::bench {

using SmallGemm = std::remove_pointer_t<detail::SmallGemmFn>;

/// compiled with -mavx2 -mfma: 256-bit vectors
SmallGemm portable_gemm_fma256;

/// compiled with -mfma -mprefer-vector-width=128: NEON's width, four floats per vector
SmallGemm portable_gemm_fma128;

}  // namespace spa::bench
