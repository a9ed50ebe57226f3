#include "envs/common/numpy_random.hpp"

namespace csro::envs {

std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  const double step = n > 1 ? (hi - lo) / (n - 1) : 0.0;
  for (int k = 0; k < n; ++k) v[static_cast<std::size_t>(k)] = lo + k * step;
  if (n > 1) v.back() = hi;
  return v;
}

}  // namespace csro::envs
