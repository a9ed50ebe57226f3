// The MuJoCo reference backend's environments, for the registry (compiled with CSRO_HAVE_MUJOCO).
#pragma once

#include "envs/env.hpp"

namespace csro::envs::mujoco {
using Envs = TypeList<>;
}  // namespace csro::envs::mujoco
