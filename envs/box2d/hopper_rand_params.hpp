// Hopper-Rand-Params on Box2D (environments.md 2.5): 11 observations, 3 actions (gear 200).
#pragma once

#include "envs/box2d/rand_params_env.hpp"

namespace csro::envs::box2d {

class HopperRandParams final : public RandParamsEnv<HopperSpec> {
 public:
  using RandParamsEnvOn::RandParamsEnvOn;
};
static_assert(PhysicsEnv<HopperRandParams>);
static_assert(HopperRandParams::kObsDim == 11 && HopperRandParams::kActDim == 3);

}  // namespace csro::envs::box2d
