// The baseline x86-64 build of fast_tanh_kernel.hpp and the dispatch to the build cpu_isa() chose.

#include "spa/nn/fast_math.hpp"

#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/fast_tanh_kernel.hpp"

namespace spa {

namespace detail {
void fast_tanh_baseline(const float* x, float* y, std::int64_t n) { tanh_kernel(x, y, n); }

void fast_tanh_backward_baseline(const float* grad, const float* y, float* out, std::int64_t n) {
  tanh_backward_kernel(grad, y, out, n);
}
}  // namespace detail

void fast_tanh(const float* x, float* y, std::int64_t n) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: detail::fast_tanh_avx512(x, y, n); return;
    case CpuIsa::kAvx2: detail::fast_tanh_avx2(x, y, n); return;
    case CpuIsa::kBaseline: detail::fast_tanh_baseline(x, y, n); return;
  }
}

void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: detail::fast_tanh_backward_avx512(grad, y, out, n); return;
    case CpuIsa::kAvx2: detail::fast_tanh_backward_avx2(grad, y, out, n); return;
    case CpuIsa::kBaseline: detail::fast_tanh_backward_baseline(grad, y, out, n); return;
  }
}

}  // namespace spa
