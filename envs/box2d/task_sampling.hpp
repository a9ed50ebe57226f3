// The task families' samplers (environments.md 1.5, 2.2, 2.7).
//
// The reference draws its tasks from numpy's global legacy RandomState. NumpyRandom reproduces
// it: MT19937 seeded as numpy's init_genrand (which is std::mt19937's seeding) and a double
// built from two 32-bit words as ((a >> 5) * 2^26 + (b >> 6)) / 2^53. std::mt19937's output is
// fixed by the standard (unlike <random>'s distributions), so with env.task_seed = 1234 the
// hopper/walker parameter sets are CSRO's own.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "envs/box2d/planar_model.hpp"
#include "envs/box2d/planar_robot.hpp"

namespace csro::envs::box2d {

class NumpyRandom {
 public:
  explicit NumpyRandom(std::uint32_t seed) : mt_(seed) {}
  // numpy random_sample(): [0, 1) with 53 bits
  double random_sample() {
    const std::uint32_t a = static_cast<std::uint32_t>(mt_()) >> 5, b = static_cast<std::uint32_t>(mt_()) >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }
  // numpy uniform(lo, hi) = lo + (hi - lo) * random_sample()
  double uniform(double lo, double hi) { return lo + (hi - lo) * random_sample(); }

 private:
  std::mt19937 mt_;
};

// numpy linspace(lo, hi, n) in double, the last point exactly hi.
std::vector<double> linspace(double lo, double hi, int n);

// rand_param_envs sample_tasks for a hopper/walker model: per task, one uniform(-3, 3) per
// element of body_mass (nbody, with the world), body_inertia (nbody x 3), dof_damping (nv) and
// geom_friction (ngeom x 3, the floor first, then one geom per body), in that order; the
// multiplier is 1.5^u (damping 1.3^u). Only the elements a planar model feels are kept: the
// bodies' masses, their I_yy (principal index 1), the hinges' damping and the sliding friction.
std::vector<PhysicsScale> sample_rand_params(const ModelSpec& model, int n_tasks, std::uint64_t seed);

// The kept multipliers flattened: mass[body], inertia[body], damping[hinge], friction[floor, body].
constexpr int rand_param_dim(const ModelSpec& model) {
  return 2 * model.body_count + model.joint_count() + model.body_count + 1;
}
void flatten_rand_params(const ModelSpec& model, const PhysicsScale& s, float* out);

}  // namespace csro::envs::box2d
