// Hopper- and Walker-Rand-Params on MuJoCo 2.2.2: the engine-neutral task template
// (envs/planar/rand_params_env.hpp) on mujoco::PlanarRobot, whose set_scale writes the task's
// multipliers into the compiled model as rand_param_envs does (environments.md 2.5-2.7).
#pragma once

#include <cstddef>
#include <span>

#include "envs/env.hpp"
#include "envs/mujoco/robots.hpp"
#include "envs/planar/rand_params_env.hpp"

namespace csro::envs {
extern template class RandParamsEnvOn<HopperSpec, mujoco::PlanarRobot>;
extern template class RandParamsEnvOn<WalkerSpec, mujoco::PlanarRobot>;
}  // namespace csro::envs

namespace csro::envs::mujoco {

// Spec's healthy rule on raw mjData arrays (d->qpos, d->qvel), for tests and tools; the envs
// use Spec itself.
template <class Spec>
struct OnMjData : Spec {
  static bool healthy(const double* qpos, const double* qvel) noexcept {
    constexpr std::size_t n = Spec::kModel.dof_count();
    return Spec::healthy(std::span<const double, n>(qpos, n), std::span<const double, n>(qvel, n));
  }
};

template <class Spec>
class RandParamsEnv : public RandParamsEnvOn<Spec, PlanarRobot> {
 public:
  using RandParamsEnvOn<Spec, PlanarRobot>::RandParamsEnvOn;
  Sim& sim() noexcept { return this->robot().sim(); }
};

}  // namespace csro::envs::mujoco
