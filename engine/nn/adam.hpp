// Adam with PyTorch semantics (torch.optim.Adam: no weight decay, no amsgrad), one step counter per
// optimizer. The bias corrections are folded in double precision, as torch does with Python
// floats, and handed to the kernel rounded to float (kernels::AdamArgs).
#pragma once

#include <cmath>
#include <cstdint>

#include "kernels/kernels.hpp"

namespace csro::nn {

struct AdamConfig {
  double lr = 3e-4;
  double beta1 = 0.9, beta2 = 0.999;
  double eps = 1e-8;
};

// The kernel arguments of step t (t >= 1, the count after incrementing):
//   step_size = lr / (1 - beta1^t),  sqrt_bc2 = sqrt(1 - beta2^t)   (torch _single_tensor_adam)
inline kernels::AdamArgs adam_args(const AdamConfig& c, std::int64_t t) noexcept {
  const double bc1 = 1.0 - std::pow(c.beta1, static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(c.beta2, static_cast<double>(t));
  kernels::AdamArgs a;
  a.beta1 = static_cast<float>(c.beta1);
  a.beta2 = static_cast<float>(c.beta2);
  a.eps = static_cast<float>(c.eps);
  a.step_size = static_cast<float>(c.lr / bc1);
  a.sqrt_bc2 = static_cast<float>(std::sqrt(bc2));
  return a;
}

}  // namespace csro::nn
