#include "envs/mujoco/ant_goal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/mujoco/models.hpp"

namespace csro::envs::mujoco {
namespace {
constexpr int kTorso = 1;  // body index
// qpos0: torso origin at (0, 0, 0.75), identity quaternion, joints 0
constexpr std::array<double, AntGoal::kQposDim> kQpos0 = {0, 0, 0.75, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
}  // namespace

AntGoal::AntGoal(const TaskFamily& family) : sim_(model_xml(Robot::kAnt), model_name(Robot::kAnt)) {
  if (family.n_tasks < 1) throw std::invalid_argument("ant_goal: n_tasks must be at least 1");
  if (sim_.nq() != kQposDim || sim_.nv() != kQvelDim || sim_.model()->nu != kActDim)
    throw std::logic_error("ant_goal: the MuJoCo model does not have the expected dofs");
  goals_ = ant_goals(family);
  set_task(0);
}

void AntGoal::set_task(int task) noexcept {
  task_ = task;
  steps_ = 0;
  sim_.reset(kQpos0, std::array<double, kQvelDim>{});
}

AntGoal::Obs AntGoal::reset(UniformSource noise) noexcept {
  std::array<double, kQposDim> qpos = kQpos0;
  std::array<double, kQvelDim> qvel{};
  for (double& q : qpos) q += uniform_noise(noise, -0.1f, 0.1f);
  for (double& v : qvel) v = 0.1f * normal_noise(noise);
  sim_.reset(qpos, qvel);
  steps_ = 0;
  return observe();
}

AntGoal::Obs AntGoal::observe() const noexcept {
  const mjData* d = sim_.data();
  Obs obs;
  for (int i = 0; i < kQposDim; ++i) obs[i] = static_cast<float>(d->qpos[i]);
  for (int i = 0; i < kQvelDim; ++i) obs[kQposDim + i] = static_cast<float>(d->qvel[i]);
  return obs;
}

StepResult<AntGoal::kObsDim> AntGoal::step(const Act& action) noexcept {
  mjData* d = sim_.data();
  const double ctrl_sq = write_controls<kActDim>(d, action, -1.0f, 1.0f);
  sim_.step(kFrameSkip);
  ++steps_;
  const mjModel* m = sim_.model();
  const double* p = d->xpos + 3 * kTorso;
  const float* g = &goals_[2 * static_cast<std::size_t>(task_)];
  const double goal_reward = -(std::abs(p[0] - g[0]) + std::abs(p[1] - g[1]));
  double contact_sq = 0.0;  // 0 here: cfrc_ext is never computed (CSRO parity)
  for (int i = 0; i < 6 * m->nbody; ++i) {
    const double f = std::clamp(d->cfrc_ext[i], -1.0, 1.0);
    contact_sq += f * f;
  }
  StepResult<kObsDim> out;
  out.obs = observe();
  out.reward = static_cast<float>(goal_reward - kCtrlCost * ctrl_sq - kContactCost * contact_sq);
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::mujoco
