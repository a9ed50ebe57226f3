#include "envs/ode/planar_envs.hpp"

// the ODE instances are compiled once, here
template class csro::envs::HalfCheetahVelOn<csro::envs::ode::PlanarRobot>;
template class csro::envs::RandParamsEnvOn<csro::envs::HopperSpec, csro::envs::ode::PlanarRobot>;
template class csro::envs::RandParamsEnvOn<csro::envs::WalkerSpec, csro::envs::ode::PlanarRobot>;
