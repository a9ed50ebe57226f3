// Humanoid-Dir on MuJoCo 2.2.2: the engine-neutral task (envs/common/humanoid_dir.hpp) on
// mujoco::HumanoidRobot (environments.md 2.4): cinert, cvel, qfrc_actuator and cfrc_ext come
// straight from mjData (the last mj_step's forward pass), the COM from xipos.
#pragma once

#include <array>

#include "envs/common/humanoid_dir.hpp"
#include "envs/env.hpp"
#include "envs/mujoco/robots.hpp"

namespace csro::envs {
extern template class HumanoidDirOn<mujoco::HumanoidRobot>;
}  // namespace csro::envs

namespace csro::envs::mujoco {

class HumanoidDir final : public HumanoidDirOn<HumanoidRobot> {
 public:
  using HumanoidDirOn::HumanoidDirOn;
  Sim& sim() noexcept { return robot().sim(); }
  // sum(m_i xipos_i) / sum(m_i), x and y
  void mass_center(double out[2]) const noexcept {
    const std::array<double, 2> c = robot().mass_center_xy();
    out[0] = c[0];
    out[1] = c[1];
  }
};
static_assert(PhysicsEnv<HumanoidDir>);
static_assert(HumanoidDir::kBackend == "mujoco");

}  // namespace csro::envs::mujoco
