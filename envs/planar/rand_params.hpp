// The rand-params task family of hopper and walker (environments.md 2.7), shared by every backend.
#pragma once

#include <cstdint>
#include <vector>

#include "envs/common/numpy_random.hpp"
#include "envs/planar/planar_model.hpp"

namespace csro::envs {

// rand_param_envs sample_tasks for a hopper/walker model: per task, one uniform(-3, 3) per
// element of body_mass (nbody, with the world), body_inertia (nbody x 3), dof_damping (nv) and
// geom_friction (ngeom x 3, the floor first, then one geom per body), in that order; the
// multiplier is 1.5^u (damping 1.3^u). Only the elements a planar model feels are kept: the
// bodies' masses, their I_yy (principal index 1), the hinges' damping and the sliding friction.
std::vector<PhysicsScale> sample_rand_params(const ModelSpec& model, int n_tasks,
                                             std::uint64_t seed);

// The kept multipliers flattened: mass[body], inertia[body], damping[hinge], friction[floor, body].
constexpr int rand_param_dim(const ModelSpec& model) {
  return 2 * model.body_count + model.joint_count() + model.body_count + 1;
}
void flatten_rand_params(const ModelSpec& model, const PhysicsScale& s, float* out);

}  // namespace csro::envs
