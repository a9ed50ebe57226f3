#include "envs/mujoco/envs.hpp"

// the MuJoCo instances are compiled once, here
template class csro::envs::HalfCheetahVelOn<csro::envs::mujoco::PlanarRobot>;
template class csro::envs::RandParamsEnvOn<csro::envs::HopperSpec, csro::envs::mujoco::PlanarRobot>;
template class csro::envs::RandParamsEnvOn<csro::envs::WalkerSpec, csro::envs::mujoco::PlanarRobot>;
template class csro::envs::AntGoalOn<csro::envs::mujoco::AntRobot>;
template class csro::envs::HumanoidDirOn<csro::envs::mujoco::HumanoidRobot>;
