// Dense<In, Out, Act>: the typed view of one layer of an Mlp, y = act(x W + b).
//
//   W: In x Out row-major (weights[in][out], so the forward is a gemm with B = W), b: Out.
//
// The storage belongs to the owning Mlp's arena blocks (engine/nn/mlp_core.hpp); a Dense is four
// pointers with the shape in its type, handed out by Mlp::layer<I>(). A standalone dense layer
// with its own optimizer is a one-layer Mlp: DenseNet<In, Out, Act> below.
#pragma once

#include <Eigen/Core>

#include "engine/memory/views.hpp"
#include "kernels/kernels.hpp"

namespace csro::nn {

template <int In, int Out, kernels::Act A>
struct Dense {
  static_assert(In > 0 && Out > 0);
  static constexpr int kIn = In;
  static constexpr int kOut = Out;
  static constexpr kernels::Act kAct = A;
  static constexpr std::size_t kParams = static_cast<std::size_t>(In) * Out + Out;

  float* w = nullptr;   // In x Out
  float* b = nullptr;   // Out
  float* dw = nullptr;  // In x Out, accumulated gradient
  float* db = nullptr;  // Out

  MatMap<In, Out> weights() const { return MatMap<In, Out>(w); }
  Eigen::Map<Vec<Out>, Eigen::Aligned64> bias() const {
    return Eigen::Map<Vec<Out>, Eigen::Aligned64>(b);
  }
  MatMap<In, Out> weight_grad() const { return MatMap<In, Out>(dw); }
  Eigen::Map<Vec<Out>, Eigen::Aligned64> bias_grad() const {
    return Eigen::Map<Vec<Out>, Eigen::Aligned64>(db);
  }
};

}  // namespace csro::nn
