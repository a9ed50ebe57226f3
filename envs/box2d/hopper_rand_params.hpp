// Hopper-Rand-Params on Box2D (environments.md 2.5): 11 observations, 3 actions (gear 200).
#pragma once

#include "envs/box2d/rand_params_env.hpp"

namespace csro::envs::box2d {

struct HopperSpec {
  static constexpr std::string_view kName = "hopper_rand_params";
  static constexpr const ModelSpec& kModel = kHopper;
  // rand_param_envs hopper: finite state, |qpos[2:]| and |qvel| < 100, height > 0.7, |rooty| < 0.2
  template <class State>
  static bool healthy(const State& qpos, const State& qvel) noexcept {
    for (std::size_t i = 0; i < qpos.size(); ++i) {
      if (!std::isfinite(qpos[i]) || !std::isfinite(qvel[i])) return false;
      if ((i >= 2 && !(std::abs(qpos[i]) < 100.0f)) || !(std::abs(qvel[i]) < 100.0f)) return false;
    }
    return qpos[1] > 0.7f && std::abs(qpos[2]) < 0.2f;
  }
};

class HopperRandParams final : public RandParamsEnv<HopperSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<HopperRandParams>);
static_assert(HopperRandParams::kObsDim == 11 && HopperRandParams::kActDim == 3);

}  // namespace csro::envs::box2d
