// Walker-Rand-Params on MuJoCo 2.2.2 (environments.md 2.6): 17 observations, 6 actions (gear 100).
#pragma once

#include "envs/mujoco/rand_params_env.hpp"

namespace csro::envs::mujoco {

using WalkerSpec = OnMjData<envs::WalkerSpec>;

class WalkerRandParams final : public RandParamsEnv<envs::WalkerSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<WalkerRandParams>);
static_assert(WalkerRandParams::kObsDim == 17 && WalkerRandParams::kActDim == 6);

}  // namespace csro::envs::mujoco
