// The ODE backend's environments, for the registry.
#pragma once

#include "envs/env.hpp"

namespace csro::envs::ode {
using Envs = TypeList<>;
}  // namespace csro::envs::ode
