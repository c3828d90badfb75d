// One build of the loops in flat_adam_kernel.hpp per instruction set: libspa/nn/CMakeLists.txt
// compiles this file once with SPA_AVX2_FLAGS and SPA_ISA_SUFFIX=avx2 (adam_avx2, ...) and once
// with SPA_AVX512_FLAGS and SPA_ISA_SUFFIX=avx512; each is only called after cpu_isa() chose it.

#include "spa/nn/flat_adam.hpp"
#include "spa/nn/flat_adam_kernel.hpp"
#include "spa/nn/isa_name.hpp"


namespace spa::detail {

void SPA_ISA_NAME(adam)(float* params, const float* grads, float* m, float* v, std::int64_t size, float b1,
                        float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2, float eps,
                        float step_size) {
  adam_kernel(params, grads, m, v, size, b1, b2, one_minus_b1, one_minus_b2, inv_sqrt_bc2, eps, step_size);
}

void SPA_ISA_NAME(soft_update)(float* target, const float* online, std::int64_t size, float t) {
  soft_update_kernel(target, online, size, t);
}

}  // namespace spa::detail
