// gym's reset noise from the env API's UniformSource (environments.md 2.2, 2.5, 2.6): a fixed
// number of uniforms per call, so a reset always consumes the same stretch of the stream.
#pragma once

#include <cmath>
#include <numbers>

#include "envs/env.hpp"

namespace csro::envs {

// U(lo, hi) as numpy's uniform: lo + (hi - lo) * u; one uniform.
inline float uniform_noise(const UniformSource& noise, float lo, float hi) noexcept {
  return lo + (hi - lo) * noise();
}

// N(0, 1) by Box-Muller (the cosine branch); two uniforms. 1 - u is in (0, 1], so the log is
// finite.
inline float normal_noise(const UniformSource& noise) noexcept {
  const double u1 = noise(), u2 = noise();
  return static_cast<float>(std::sqrt(-2.0 * std::log(1.0 - u1)) *
                            std::cos(2.0 * std::numbers::pi * u2));
}

}  // namespace csro::envs
