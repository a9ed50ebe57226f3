// The planar robots on ODE 0.16 (environments.md 2.2, 2.5-2.7, 7.4): the engine-neutral tasks
// (envs/planar/) on ode::PlanarRobot, under the same names as their Box2D twins.
#pragma once

#include "envs/env.hpp"
#include "envs/ode/planar_robot.hpp"
#include "envs/planar/half_cheetah_vel.hpp"
#include "envs/planar/rand_params_env.hpp"

namespace csro::envs {
extern template class HalfCheetahVelOn<ode::PlanarRobot>;
extern template class RandParamsEnvOn<HopperSpec, ode::PlanarRobot>;
extern template class RandParamsEnvOn<WalkerSpec, ode::PlanarRobot>;
}  // namespace csro::envs

namespace csro::envs::ode {

using HalfCheetahVel = HalfCheetahVelOn<PlanarRobot>;
using HopperRandParams = RandParamsEnvOn<HopperSpec, PlanarRobot>;
using WalkerRandParams = RandParamsEnvOn<WalkerSpec, PlanarRobot>;

static_assert(PhysicsEnv<HalfCheetahVel> && PhysicsEnv<HopperRandParams> &&
              PhysicsEnv<WalkerRandParams>);
static_assert(HalfCheetahVel::kBackend == "ode" && HopperRandParams::kObsDim == 11 &&
              WalkerRandParams::kObsDim == 17);

}  // namespace csro::envs::ode
