// Humanoid-Dir on MuJoCo 2.2.2 (CSRO rlkit/envs/humanoid_dir.py; environments.md 2.4): gym's
// humanoid rewarded for moving its centre of mass along a direction theta,
//   r = 0.25 * (c_after - c_before) . (cos theta, sin theta) / timestep - 0.1 * sum(ctrl^2)
//       - min(5e-7 * sum(cfrc_ext^2), 10) + 5,
// c = the mass-weighted mean of the bodies' xipos (x, y), ctrl = 0.4 a (the env box is +-0.4),
// timestep = 0.003 (so 1.25 x the COM velocity over dt = 0.015). Ends when the torso height
// qpos[2] leaves (1, 2), or at 200 steps. Observation (376): qpos[2:24], qvel (23),
// cinert (14 x 10), cvel (14 x 6), qfrc_actuator (23), cfrc_ext (14 x 6, 0: no
// mj_rnePostConstraint), straight from mjData as gym reads them. Reset: qpos0 + U(-0.01, 0.01)
// on the 24 qpos, then U(-0.01, 0.01) on the 23 qvel. Tasks: envs/common/goal_tasks.
//
// set_task only sets the direction, as the reference's reset_task does (spec 1.6): the state,
// step count and episode go on until the next reset.
#pragma once

#include <vector>

#include "envs/env.hpp"
#include "envs/mujoco/sim.hpp"

namespace csro::envs::mujoco {

class HumanoidDir {
 public:
  static constexpr std::string_view kName = "humanoid_dir";
  static constexpr std::string_view kBackend = "mujoco";
  static constexpr int kObsDim = 376;
  static constexpr int kActDim = 17;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // the direction, rad
  static constexpr int kQposDim = 24, kQvelDim = 23;
  static constexpr int kBodies = 14;  // with the world
  static constexpr int kFrameSkip = 5;
  static constexpr float kCtrlRange = 0.4f;
  static constexpr double kForwardWeight = 0.25;
  static constexpr double kCtrlCost = 0.1;
  static constexpr double kImpactCost = 0.5e-6, kImpactCap = 10.0;
  static constexpr double kAliveBonus = 5.0;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  HumanoidDir() : HumanoidDir(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config)
  explicit HumanoidDir(const TaskFamily& family);

  int task_count() const noexcept { return static_cast<int>(directions_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&directions_[static_cast<std::size_t>(task)], 1};
  }
  void set_task(int task) noexcept { task_ = task; }
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { sim_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { sim_.set_state(qpos, qvel); }

  Sim& sim() noexcept { return sim_; }
  Obs observe() const noexcept;
  // sum(m_i xipos_i) / sum(m_i), x and y
  void mass_center(double out[2]) const noexcept;

 private:
  Sim sim_;
  std::vector<float> directions_;
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<HumanoidDir>);

}  // namespace csro::envs::mujoco
