// The AVX-512 build of the loops in flat_adam_kernel.hpp (compiled with -mavx512f -mavx512vl -mfma); only called
// after cpu_isa() chose it.

#include "nn/flat_adam.hpp"
#include "nn/flat_adam_kernel.hpp"

namespace spa::detail {

void adam_avx512(float* params, const float* grads, float* m, float* v, std::int64_t size,
          float b1, float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
          float eps, float step_size) {
  adam_kernel(params, grads, m, v, size, b1, b2, one_minus_b1, one_minus_b2, inv_sqrt_bc2, eps,
              step_size);
}

void soft_update_avx512(float* target, const float* online, std::int64_t size, float t) {
  soft_update_kernel(target, online, size, t);
}

}  // namespace spa::detail
