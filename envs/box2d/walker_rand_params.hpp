// Walker-Rand-Params on Box2D (environments.md 2.6): 17 observations, 6 actions (gear 100).
#pragma once

#include "envs/box2d/rand_params_env.hpp"

namespace csro::envs::box2d {

class WalkerRandParams final : public RandParamsEnv<WalkerSpec> {
 public:
  using RandParamsEnvOn::RandParamsEnvOn;
};
static_assert(PhysicsEnv<WalkerRandParams>);
static_assert(WalkerRandParams::kObsDim == 17 && WalkerRandParams::kActDim == 6);

}  // namespace csro::envs::box2d
