#include "envs/mujoco/half_cheetah_vel.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "envs/common/numpy_random.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/mujoco/models.hpp"

namespace csro::envs::mujoco {
namespace {
constexpr int kTorso = 1;  // body index
}

HalfCheetahVel::HalfCheetahVel(const TaskFamily& family)
    : sim_(model_xml(Robot::kHalfCheetah), model_name(Robot::kHalfCheetah)) {
  if (family.n_tasks < 1) throw std::invalid_argument("cheetah_vel: n_tasks must be at least 1");
  if (sim_.nq() != kQposDim || sim_.nv() != kQvelDim || sim_.model()->nu != kActDim)
    throw std::logic_error("cheetah_vel: the MuJoCo model does not have the expected dofs");
  // the Box2D env's table (envs/box2d/half_cheetah_vel.cpp)
  velocities_.resize(static_cast<std::size_t>(family.n_tasks));
  if (family.randomize) {
    NumpyRandom rng(static_cast<std::uint32_t>(family.seed));
    for (float& v : velocities_) v = static_cast<float>(rng.uniform(1.0, 3.0));
  } else {
    const std::vector<double> grid = linspace(1.0, 3.0, family.n_tasks);
    for (std::size_t k = 0; k < grid.size(); ++k) velocities_[k] = static_cast<float>(grid[k]);
  }
  set_task(0);
}

void HalfCheetahVel::set_task(int task) noexcept {
  task_ = task;
  steps_ = 0;
  const std::array<double, kQposDim> qpos{};
  const std::array<double, kQvelDim> qvel{};
  sim_.reset(qpos, qvel);
}

HalfCheetahVel::Obs HalfCheetahVel::reset(UniformSource noise) noexcept {
  std::array<double, kQposDim> qpos{};
  std::array<double, kQvelDim> qvel{};
  for (double& q : qpos) q = uniform_noise(noise, -0.1f, 0.1f);
  for (double& v : qvel) v = 0.1f * normal_noise(noise);
  sim_.reset(qpos, qvel);
  steps_ = 0;
  return observe();
}

HalfCheetahVel::Obs HalfCheetahVel::observe() const noexcept {
  const mjData* d = sim_.data();
  Obs obs;
  for (int i = 0; i < 8; ++i) obs[i] = static_cast<float>(d->qpos[i + 1]);
  for (int i = 0; i < 9; ++i) obs[8 + i] = static_cast<float>(d->qvel[i]);
  for (int i = 0; i < 3; ++i) obs[17 + i] = static_cast<float>(d->xpos[3 * kTorso + i]);
  return obs;
}

StepResult<HalfCheetahVel::kObsDim> HalfCheetahVel::step(const Act& action) noexcept {
  mjData* d = sim_.data();
  const double ctrl_sq = write_controls<kActDim>(d, action, -1.0f, 1.0f);
  const double x_before = d->qpos[0];
  sim_.step(kFrameSkip);
  ++steps_;
  StepResult<kObsDim> out;
  out.obs = observe();
  const double v = (d->qpos[0] - x_before) / dt();
  out.reward = static_cast<float>(-std::abs(v - target_velocity()) - kCtrlCost * ctrl_sq);
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::mujoco
