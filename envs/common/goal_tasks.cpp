#include "envs/common/goal_tasks.hpp"

#include <cmath>
#include <numbers>

#include "envs/common/numpy_random.hpp"

namespace csro::envs {
namespace {

// numpy: linspace(0, 2pi, n + 1)[:-1], or n draws of uniform(0, 2pi); the config caps the seed at
// 2^31 - 1
std::vector<double> angles(const TaskFamily& family) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (!family.randomize) {
    std::vector<double> grid = linspace(0.0, kTwoPi, family.n_tasks + 1);
    grid.pop_back();
    return grid;
  }
  NumpyRandom rng(static_cast<std::uint32_t>(family.seed));
  std::vector<double> drawn(static_cast<std::size_t>(family.n_tasks));
  for (double& a : drawn) a = rng.uniform(0.0, kTwoPi);
  return drawn;
}

}  // namespace

std::vector<float> ant_goals(const TaskFamily& family) {
  constexpr double kRadius = 2.0;
  std::vector<float> goals;
  goals.reserve(2 * static_cast<std::size_t>(family.n_tasks));
  for (const double phi : angles(family)) {
    goals.push_back(static_cast<float>(kRadius * std::cos(phi)));
    goals.push_back(static_cast<float>(kRadius * std::sin(phi)));
  }
  return goals;
}

std::vector<float> humanoid_directions(const TaskFamily& family) {
  std::vector<float> out;
  for (const double theta : angles(family)) out.push_back(static_cast<float>(theta));
  return out;
}

}  // namespace csro::envs
