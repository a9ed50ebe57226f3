#include "envs/box2d/half_cheetah_vel.hpp"

#include <cmath>
#include <stdexcept>

#include "envs/common/reset_noise.hpp"
#include "envs/common/numpy_random.hpp"

namespace csro::envs::box2d {
namespace {
constexpr int kDofs = kCheetah.dof_count();
static_assert(kDofs == 9 && kCheetah.joint_count() == HalfCheetahVel::kActDim);
}  // namespace

HalfCheetahVel::HalfCheetahVel(const TaskFamily& family, const RobotOptions& options)
    : robot_(kCheetah, options) {
  if (family.n_tasks < 1) throw std::invalid_argument("cheetah_vel: n_tasks must be at least 1");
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
  std::array<float, kDofs> qpos{}, qvel{};
  robot_.set_state(qpos, qvel);
}

HalfCheetahVel::Obs HalfCheetahVel::reset(UniformSource noise) noexcept {
  std::array<float, kDofs> qpos{}, qvel{};
  for (float& q : qpos) q = uniform_noise(noise, -0.1f, 0.1f);
  for (float& v : qvel) v = 0.1f * normal_noise(noise);
  robot_.set_state(qpos, qvel);
  steps_ = 0;
  return observe();
}

HalfCheetahVel::Obs HalfCheetahVel::observe() const noexcept {
  std::array<float, kDofs> qpos{}, qvel{};
  robot_.get_state(qpos, qvel);
  Obs obs;
  for (int i = 0; i < 8; ++i) obs[i] = qpos[static_cast<std::size_t>(i + 1)];
  for (int i = 0; i < 9; ++i) obs[8 + i] = qvel[static_cast<std::size_t>(i)];
  // get_body_com("torso") is the frame origin: (rootx, 0, 0.7 + rootz)
  obs[17] = qpos[0];
  obs[18] = 0.0f;
  obs[19] = qpos[1] + kCheetah.root_z_ref;
  return obs;
}

StepResult<HalfCheetahVel::kObsDim> HalfCheetahVel::step(const Act& action) noexcept {
  std::array<float, kActDim> ctrl{};
  const double ctrl_sq = controls_of<kActDim>(action, ctrl);
  const float x_before = robot_.root_x();
  robot_.step(ctrl);
  ++steps_;
  StepResult<kObsDim> out;
  out.obs = observe();
  const double v = (static_cast<double>(out.obs[17]) - x_before) / kCheetah.control_dt();
  out.reward = static_cast<float>(-std::abs(v - target_velocity()) - kCtrlCost * ctrl_sq);
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::box2d
