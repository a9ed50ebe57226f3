// Hopper-Rand-Params on MuJoCo 2.2.2 (environments.md 2.5): 11 observations, 3 actions (gear 200).
#pragma once

#include "envs/mujoco/rand_params_env.hpp"

namespace csro::envs::mujoco {

using HopperSpec = OnMjData<envs::HopperSpec>;

class HopperRandParams final : public RandParamsEnv<envs::HopperSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<HopperRandParams>);
static_assert(HopperRandParams::kObsDim == 11 && HopperRandParams::kActDim == 3);

}  // namespace csro::envs::mujoco
