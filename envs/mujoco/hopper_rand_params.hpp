// Hopper-Rand-Params on MuJoCo 2.2.2 (environments.md 2.5): 11 observations, 3 actions (gear 200).
#pragma once

#include <span>

#include "envs/mujoco/rand_params_env.hpp"
#include "envs/planar/rand_params_env.hpp"

namespace csro::envs::mujoco {

struct HopperSpec {
  static constexpr std::string_view kName = "hopper_rand_params";
  static constexpr const ModelSpec& kModel = kHopper;
  static constexpr Robot kRobot = Robot::kHopper;
  // the other backends' rule (envs/planar/rand_params_env.hpp) on MuJoCo's doubles
  static bool healthy(const double* qpos, const double* qvel) noexcept {
    constexpr std::size_t n = kModel.dof_count();
    return envs::HopperSpec::healthy(std::span<const double, n>(qpos, n), std::span<const double, n>(qvel, n));
  }
};

class HopperRandParams final : public RandParamsEnv<HopperSpec> {
 public:
  using RandParamsEnv::RandParamsEnv;
};
static_assert(PhysicsEnv<HopperRandParams>);
static_assert(HopperRandParams::kObsDim == 11 && HopperRandParams::kActDim == 3);

}  // namespace csro::envs::mujoco
