#include "learn/fast_math.hpp"

#include "learn/cpu_isa.hpp"
#include "learn/fast_tanh_kernel.hpp"

namespace spa {

// defined in fast_math_avx512.cpp (-mavx512f) and fast_math_avx2.cpp (-mavx2 -mfma)
void fast_tanh_avx512(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx512(const float* grad, const float* y, float* out, std::int64_t n);
void fast_tanh_avx2(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx2(const float* grad, const float* y, float* out, std::int64_t n);

void fast_tanh(const float* x, float* y, std::int64_t n) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: fast_tanh_avx512(x, y, n); return;
    case CpuIsa::kAvx2: fast_tanh_avx2(x, y, n); return;
    case CpuIsa::kBaseline: tanh_kernel(x, y, n); return;
  }
}

void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: fast_tanh_backward_avx512(grad, y, out, n); return;
    case CpuIsa::kAvx2: fast_tanh_backward_avx2(grad, y, out, n); return;
    case CpuIsa::kBaseline: tanh_backward_kernel(grad, y, out, n); return;
  }
}

}  // namespace spa
