// Walker-Rand-Params on MuJoCo 2.2.2 (environments.md 2.6): 17 observations, 6 actions (gear 100).
#pragma once

#include <span>

#include "envs/mujoco/rand_params_env.hpp"
#include "envs/planar/rand_params_env.hpp"

namespace csro::envs::mujoco {

struct WalkerSpec {
  static constexpr std::string_view kName = "walker_rand_params";
  static constexpr const ModelSpec& kModel = kWalker;
  static constexpr Robot kRobot = Robot::kWalker2d;
  // the other backends' rule (envs/planar/rand_params_env.hpp) on MuJoCo's doubles
  static bool healthy(const double* qpos, const double* qvel) noexcept {
    constexpr std::size_t n = kModel.dof_count();
    return envs::WalkerSpec::healthy(std::span<const double, n>(qpos, n), std::span<const double, n>(qvel, n));
  }
};

class WalkerRandParams final : public RandParamsEnv<WalkerSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<WalkerRandParams>);
static_assert(WalkerRandParams::kObsDim == 17 && WalkerRandParams::kActDim == 6);

}  // namespace csro::envs::mujoco
