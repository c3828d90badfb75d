#include "learn/fast_math.hpp"

#include "learn/fast_tanh_kernel.hpp"

namespace spa {

// defined in fast_math_avx512.cpp (-mavx512f) and fast_math_avx2.cpp (-mavx2 -mfma)
void fast_tanh_avx512(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx512(const float* grad, const float* y, float* out, std::int64_t n);
void fast_tanh_avx2(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx2(const float* grad, const float* y, float* out, std::int64_t n);

namespace {

enum class Isa { kAvx512, kAvx2, kBaseline };

Isa detect() {
#if defined(__x86_64__) || defined(__i386__)
  if (__builtin_cpu_supports("avx512f")) return Isa::kAvx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::kAvx2;
#endif
  return Isa::kBaseline;
}

Isa isa() {
  static const Isa chosen = detect();
  return chosen;
}

}  // namespace

const char* fast_math_isa() {
  switch (isa()) {
    case Isa::kAvx512: return "avx512";
    case Isa::kAvx2: return "avx2";
    case Isa::kBaseline: break;
  }
  return "baseline";
}

void fast_tanh(const float* x, float* y, std::int64_t n) {
  switch (isa()) {
    case Isa::kAvx512: fast_tanh_avx512(x, y, n); return;
    case Isa::kAvx2: fast_tanh_avx2(x, y, n); return;
    case Isa::kBaseline: tanh_kernel(x, y, n); return;
  }
}

void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n) {
  switch (isa()) {
    case Isa::kAvx512: fast_tanh_backward_avx512(grad, y, out, n); return;
    case Isa::kAvx2: fast_tanh_backward_avx2(grad, y, out, n); return;
    case Isa::kBaseline: tanh_backward_kernel(grad, y, out, n); return;
  }
}

}  // namespace spa
