#include "envs/box2d/half_cheetah_vel.hpp"

// the Box2D instance is compiled once, here
template class csro::envs::HalfCheetahVelOn<csro::envs::box2d::PlanarRobot>;
