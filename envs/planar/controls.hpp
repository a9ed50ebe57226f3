// The motor controls of a planar robot's action, shared by every backend's planar envs.
#pragma once

#include <array>
#include <cstddef>

#include "envs/env.hpp"

namespace csro::envs {

// The motor controls of an action in [-1, 1]^N (every planar robot's ctrlrange is [-1, 1]) and
// their squared norm for the control cost.
template <int N, class Action>
double controls_of(const Action& action, std::array<float, N>& ctrl) noexcept {
  double sq = 0.0;
  for (int i = 0; i < N; ++i) {
    const float u = denormalize_action(action[i], -1.0f, 1.0f);
    ctrl[static_cast<std::size_t>(i)] = u;
    sq += static_cast<double>(u) * u;
  }
  return sq;
}

}  // namespace csro::envs
