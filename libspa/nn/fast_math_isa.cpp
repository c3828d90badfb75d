// One build of the kernels in fast_tanh_kernel.hpp per instruction set: libspa/nn/CMakeLists.txt
// compiles this file once with SPA_AVX2_FLAGS and SPA_ISA_SUFFIX=avx2 (fast_tanh_avx2, ...) and
// once with SPA_AVX512_FLAGS and SPA_ISA_SUFFIX=avx512; each is only called after cpu_isa()
// chose it.

#include "spa/nn/fast_math.hpp"
#include "spa/nn/fast_tanh_kernel.hpp"
#include "spa/nn/isa_name.hpp"


namespace spa::detail {

void SPA_ISA_NAME(fast_tanh)(const float* x, float* y, std::int64_t n) { tanh_kernel(x, y, n); }

void SPA_ISA_NAME(fast_tanh_backward)(const float* grad, const float* y, float* out, std::int64_t n) {
  tanh_backward_kernel(grad, y, out, n);
}

}  // namespace spa::detail
