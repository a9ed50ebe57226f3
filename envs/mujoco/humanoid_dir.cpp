#include "envs/mujoco/humanoid_dir.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/mujoco/models.hpp"

namespace csro::envs::mujoco {
namespace {
// qpos0: torso origin at (0, 0, 1.4), identity quaternion, joints 0
constexpr std::array<double, HumanoidDir::kQposDim> kQpos0 = {0, 0, 1.4, 1, 0, 0, 0};
constexpr float kResetNoise = 0.01f;
}  // namespace

HumanoidDir::HumanoidDir(const TaskFamily& family)
    : sim_(model_xml(Robot::kHumanoid), model_name(Robot::kHumanoid)) {
  if (family.n_tasks < 1) throw std::invalid_argument("humanoid_dir: n_tasks must be at least 1");
  const mjModel* m = sim_.model();
  if (m->nq != kQposDim || m->nv != kQvelDim || m->nu != kActDim || m->nbody != kBodies)
    throw std::logic_error("humanoid_dir: the MuJoCo model does not have the expected dofs");
  directions_ = humanoid_directions(family);
  sim_.reset(kQpos0, std::array<double, kQvelDim>{});
}

HumanoidDir::Obs HumanoidDir::reset(UniformSource noise) noexcept {
  std::array<double, kQposDim> qpos = kQpos0;
  std::array<double, kQvelDim> qvel{};
  for (double& q : qpos) q += uniform_noise(noise, -kResetNoise, kResetNoise);
  for (double& v : qvel) v = uniform_noise(noise, -kResetNoise, kResetNoise);
  sim_.reset(qpos, qvel);
  steps_ = 0;
  return observe();
}

HumanoidDir::Obs HumanoidDir::observe() const noexcept {
  const mjData* d = sim_.data();
  Obs obs;
  int k = 0;
  auto put = [&](const mjtNum* src, int n) {
    for (int i = 0; i < n; ++i) obs[k++] = static_cast<float>(src[i]);
  };
  put(d->qpos + 2, kQposDim - 2);
  put(d->qvel, kQvelDim);
  put(d->cinert, 10 * kBodies);
  put(d->cvel, 6 * kBodies);
  put(d->qfrc_actuator, kQvelDim);
  put(d->cfrc_ext, 6 * kBodies);
  return obs;
}

void HumanoidDir::mass_center(double out[2]) const noexcept {
  const mjModel* m = sim_.model();
  const mjData* d = sim_.data();
  double total = 0.0, x = 0.0, y = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    total += m->body_mass[b];
    x += m->body_mass[b] * d->xipos[3 * b];
    y += m->body_mass[b] * d->xipos[3 * b + 1];
  }
  out[0] = x / total;
  out[1] = y / total;
}

StepResult<HumanoidDir::kObsDim> HumanoidDir::step(const Act& action) noexcept {
  mjData* d = sim_.data();
  double before[2], after[2];
  mass_center(before);
  const double ctrl_sq = write_controls<kActDim>(d, action, -kCtrlRange, kCtrlRange);
  sim_.step(kFrameSkip);
  ++steps_;
  mass_center(after);
  const double theta = directions_[static_cast<std::size_t>(task_)];
  const double forward = kForwardWeight *
                         ((after[0] - before[0]) * std::cos(theta) + (after[1] - before[1]) * std::sin(theta)) /
                         sim_.model()->opt.timestep;
  double impact_sq = 0.0;  // 0 here: cfrc_ext is never computed (CSRO parity)
  for (int i = 0; i < 6 * kBodies; ++i) impact_sq += d->cfrc_ext[i] * d->cfrc_ext[i];
  StepResult<kObsDim> out;
  out.obs = observe();
  out.reward = static_cast<float>(forward - kCtrlCost * ctrl_sq - std::min(kImpactCost * impact_sq, kImpactCap) +
                                  kAliveBonus);
  out.terminated = d->qpos[2] < 1.0 || d->qpos[2] > 2.0;
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::mujoco
