// The AVX-512 build of the kernels in fast_tanh_kernel.hpp (compiled with SPA_AVX512_FLAGS:
// -mavx512f -mavx512vl -mfma, 512-bit vectors preferred; libspa/nn/CMakeLists.txt); only called
// after cpu_isa() chose it.

#include "nn/fast_math.hpp"
#include "nn/fast_tanh_kernel.hpp"

namespace spa::detail {

void fast_tanh_avx512(const float* x, float* y, std::int64_t n) { tanh_kernel(x, y, n); }

void fast_tanh_backward_avx512(const float* grad, const float* y, float* out, std::int64_t n) {
  tanh_backward_kernel(grad, y, out, n);
}

}  // namespace spa::detail
