// Test-only double-precision re-implementation of an Mlp forward, for finite differences.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "engine/nn/mlp_core.hpp"

namespace csro::test {

// The net's parameter block widened to double (same offsets as MlpCore's blocks).
inline std::vector<double> params_as_double(const nn::MlpCore& net) {
  const auto p = net.params();
  return std::vector<double>(p.begin(), p.end());
}

inline double act_double(nn::Act act, double z) {
  switch (act) {
    case nn::Act::identity:
      return z;
    case nn::Act::relu:
      return z > 0.0 ? z : 0.0;
    case nn::Act::tanh:
      return std::tanh(z);
  }
  return z;
}

// y (rows x out_L) of the net's architecture with parameters p and inputs x, in double.
inline std::vector<double> forward_double(const nn::MlpCore& net, const std::vector<double>& p,
                                          const std::vector<double>& x, int rows) {
  std::vector<double> in = x, out;
  for (int l = 0; l < net.layers(); ++l) {
    const nn::LayerShape s = net.shape(l);
    const double* w = p.data() + net.w_offset(l);
    const double* b = p.data() + net.b_offset(l);
    out.assign(static_cast<std::size_t>(rows) * s.out, 0.0);
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < s.out; ++j) {
        double z = b[j];
        for (int i = 0; i < s.in; ++i)
          z += in[static_cast<std::size_t>(r) * s.in + i] * w[i * s.out + j];
        out[static_cast<std::size_t>(r) * s.out + j] = act_double(s.act, z);
      }
    in.swap(out);
  }
  return in;
}

// L = sum_i R_i y_i: its gradient is the backward of dY = R.
inline double weighted_sum(const std::vector<double>& y, const std::vector<float>& r) {
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) s += y[i] * static_cast<double>(r[i]);
  return s;
}

}  // namespace csro::test
