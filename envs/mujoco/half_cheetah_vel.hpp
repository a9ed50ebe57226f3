// Half-Cheetah-Vel on MuJoCo 2.2.2, the reference the Box2D/ODE ports are compared with: the
// engine-neutral task (envs/planar/half_cheetah_vel.hpp) on mujoco::PlanarRobot (environments.md
// 2.2). obs[17:20] is the torso's xpos as gym's get_body_com reads it (the last mj_step's forward
// pass, which lags qpos by the final integration step): PlanarRobot::torso_xpos.
#pragma once

#include "envs/env.hpp"
#include "envs/mujoco/robots.hpp"
#include "envs/planar/half_cheetah_vel.hpp"

namespace csro::envs {
extern template class HalfCheetahVelOn<mujoco::PlanarRobot>;
}  // namespace csro::envs

namespace csro::envs::mujoco {

class HalfCheetahVel final : public HalfCheetahVelOn<PlanarRobot> {
 public:
  using HalfCheetahVelOn::HalfCheetahVelOn;
  Sim& sim() noexcept { return robot().sim(); }
};
static_assert(PhysicsEnv<HalfCheetahVel>);
static_assert(HalfCheetahVel::kBackend == "mujoco");

}  // namespace csro::envs::mujoco
