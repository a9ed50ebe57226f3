// Ant-Goal on MuJoCo 2.2.2 (CSRO rlkit/envs/ant_goal.py; environments.md 2.3): gym's ant
// rewarded for reaching a goal on the circle of radius 2,
//   r = -(|p_x - g_x| + |p_y - g_y|) - 0.1 * sum(a^2) - 0.5e-3 * sum(clip(cfrc_ext, -1, 1)^2),
// p = the torso's xpos after the step (as gym's get_body_com reads it); cfrc_ext stays 0 because
// mj_rnePostConstraint is not called (CSRO parity, spec 6). No termination before 200 steps.
// Observation (29): qpos[0:15] (torso x, y, z, quaternion w x y z, 8 joints) + qvel[0:14].
// Reset: qpos0 + U(-0.1, 0.1) on all 15 qpos (the quaternion too; MuJoCo normalises it in its
// kinematics and integrator), then qvel 0.1 N(0, 1) on the 14 dofs. Tasks: envs/common/goal_tasks.
#pragma once

#include <vector>

#include "envs/env.hpp"
#include "envs/mujoco/sim.hpp"

namespace csro::envs::mujoco {

class AntGoal {
 public:
  static constexpr std::string_view kName = "ant_goal";
  static constexpr std::string_view kBackend = "mujoco";
  static constexpr int kObsDim = 29;
  static constexpr int kActDim = 8;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 2;  // the goal (x, y), m
  static constexpr int kQposDim = 15, kQvelDim = 14;
  static constexpr int kFrameSkip = 5;
  static constexpr double kCtrlCost = 0.1;
  static constexpr double kContactCost = 0.5 * 1e-3;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  AntGoal() : AntGoal(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config)
  explicit AntGoal(const TaskFamily& family);

  int task_count() const noexcept { return static_cast<int>(goals_.size() / 2); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&goals_[2 * static_cast<std::size_t>(task)], 2};
  }
  // Sets the goal and puts the robot back at qpos0 (CSRO's reset_task resets too).
  void set_task(int task) noexcept;
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { sim_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { sim_.set_state(qpos, qvel); }

  Sim& sim() noexcept { return sim_; }
  Obs observe() const noexcept;

 private:
  Sim sim_;
  std::vector<float> goals_;
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<AntGoal>);

}  // namespace csro::envs::mujoco
