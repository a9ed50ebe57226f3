// Half-Cheetah-Vel on Box2D: the engine-neutral task (envs/planar/half_cheetah_vel.hpp) on
// box2d::PlanarRobot (environments.md 2.2, 7.2).
#pragma once

#include "envs/box2d/planar_robot.hpp"
#include "envs/env.hpp"
#include "envs/planar/half_cheetah_vel.hpp"

namespace csro::envs {
extern template class HalfCheetahVelOn<box2d::PlanarRobot>;
}  // namespace csro::envs

namespace csro::envs::box2d {

using HalfCheetahVel = HalfCheetahVelOn<PlanarRobot>;
static_assert(PhysicsEnv<HalfCheetahVel>);
static_assert(HalfCheetahVel::kBackend == "box2d");

}  // namespace csro::envs::box2d
