// Walker-Rand-Params on Box2D (environments.md 2.6): 17 observations, 6 actions (gear 100).
#pragma once

#include "envs/box2d/rand_params_env.hpp"

namespace csro::envs::box2d {

struct WalkerSpec {
  static constexpr std::string_view kName = "walker_rand_params";
  static constexpr const ModelSpec& kModel = kWalker;
  // rand_param_envs walker2d: 0.8 < height < 2 and -1 < rooty < 1 (no finiteness/bound check)
  template <class State>
  static bool healthy(const State& qpos, const State&) noexcept {
    return qpos[1] > 0.8f && qpos[1] < 2.0f && qpos[2] > -1.0f && qpos[2] < 1.0f;
  }
};

class WalkerRandParams final : public RandParamsEnv<WalkerSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<WalkerRandParams>);
static_assert(WalkerRandParams::kObsDim == 17 && WalkerRandParams::kActDim == 6);

}  // namespace csro::envs::box2d
