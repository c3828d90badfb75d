#include "learn/fast_math.hpp"

#include "learn/fast_tanh_kernel.hpp"

namespace spa {

// defined in fast_math_avx2.cpp, compiled with -mavx2 -mfma
void fast_tanh_avx2(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx2(const float* grad, const float* y, float* out, std::int64_t n);

bool fast_math_uses_avx2() {
#if defined(__x86_64__) || defined(__i386__)
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return avx2;
#else
  return false;
#endif
}

void fast_tanh(const float* x, float* y, std::int64_t n) {
  if (fast_math_uses_avx2())
    fast_tanh_avx2(x, y, n);
  else
    tanh_kernel(x, y, n);
}

void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n) {
  if (fast_math_uses_avx2())
    fast_tanh_backward_avx2(grad, y, out, n);
  else
    tanh_backward_kernel(grad, y, out, n);
}

}  // namespace spa
