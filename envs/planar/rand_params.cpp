#include "envs/planar/rand_params.hpp"

#include <cmath>

namespace csro::envs {

std::vector<PhysicsScale> sample_rand_params(const ModelSpec& model, int n_tasks,
                                             std::uint64_t seed) {
  constexpr double kLogScaleLimit = 3.0;
  // numpy's seed must fit 32 bits; the config caps env.task_seed at 2^31 - 1
  NumpyRandom rng(static_cast<std::uint32_t>(seed));
  const int nbody = model.body_count + 1, ngeom = model.body_count + 1, nv = model.dof_count();
  auto draw = [&](double base) {
    return static_cast<float>(std::pow(base, rng.uniform(-kLogScaleLimit, kLogScaleLimit)));
  };
  std::vector<PhysicsScale> tasks(static_cast<std::size_t>(n_tasks), PhysicsScale::nominal());
  for (PhysicsScale& s : tasks) {
    for (int b = 0; b < nbody; ++b) {
      const float k = draw(1.5);
      if (b > 0) s.mass[static_cast<std::size_t>(b - 1)] = k;  // body 0 is the world
    }
    for (int b = 0; b < nbody; ++b)
      for (int c = 0; c < 3; ++c) {
        const float k = draw(1.5);
        if (b > 0 && c == 1) s.inertia[static_cast<std::size_t>(b - 1)] = k;
      }
    for (int d = 0; d < nv; ++d) {
      const float k = draw(1.3);
      if (d >= 3) s.damping[static_cast<std::size_t>(d - 3)] = k;  // root dofs have no damping
    }
    for (int g = 0; g < ngeom; ++g)
      for (int c = 0; c < 3; ++c) {
        const float k = draw(1.5);
        if (c == 0) s.friction[static_cast<std::size_t>(g)] = k;
      }
  }
  return tasks;
}

void flatten_rand_params(const ModelSpec& model, const PhysicsScale& s, float* out) {
  const auto n = static_cast<std::size_t>(model.body_count),
             j = static_cast<std::size_t>(model.joint_count());
  for (std::size_t b = 0; b < n; ++b) *out++ = s.mass[b];
  for (std::size_t b = 0; b < n; ++b) *out++ = s.inertia[b];
  for (std::size_t k = 0; k < j; ++k) *out++ = s.damping[k];
  for (std::size_t g = 0; g <= n; ++g) *out++ = s.friction[g];
}

}  // namespace csro::envs
