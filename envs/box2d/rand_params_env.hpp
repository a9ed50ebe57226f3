// Hopper- and Walker-Rand-Params on Box2D: the engine-neutral task template
// (envs/planar/rand_params_env.hpp) on box2d::PlanarRobot (environments.md 2.5-2.7, 7.2).
#pragma once

#include "envs/box2d/planar_robot.hpp"
#include "envs/planar/rand_params_env.hpp"

namespace csro::envs::box2d {

template <class Spec>
using RandParamsEnv = RandParamsEnvOn<Spec, PlanarRobot>;
using csro::envs::HopperSpec;
using csro::envs::WalkerSpec;

}  // namespace csro::envs::box2d
