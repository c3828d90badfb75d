#pragma once
// SPA_ISA_NAME(f): f_avx2 or f_avx512, for the sources that libspa/nn/CMakeLists.txt compiles once
// per instruction set with SPA_ISA_SUFFIX defined (flat_adam_isa.cpp, fast_math_isa.cpp).

#ifndef SPA_ISA_SUFFIX
#error "this file is compiled once per instruction set with SPA_ISA_SUFFIX=avx2 or avx512 (libspa/nn/CMakeLists.txt)"
#endif
#define SPA_ISA_CAT2(a, b) a##_##b
#define SPA_ISA_CAT(a, b) SPA_ISA_CAT2(a, b)
#define SPA_ISA_NAME(name) SPA_ISA_CAT(name, SPA_ISA_SUFFIX)
