// The AVX2 + FMA build of the kernels in fast_tanh_kernel.hpp (compiled with -mavx2 -mfma); only called
// after cpu_isa() chose it.

#include "nn/fast_math.hpp"
#include "nn/fast_tanh_kernel.hpp"

namespace spa::detail {

void fast_tanh_avx2(const float* x, float* y, std::int64_t n) { tanh_kernel(x, y, n); }

void fast_tanh_backward_avx2(const float* grad, const float* y, float* out, std::int64_t n) {
  tanh_backward_kernel(grad, y, out, n);
}

}  // namespace spa::detail
