// Ant-Goal on ODE (CSRO rlkit/envs/ant_goal.py; environments.md 2.3, 3.4, 7.4): gym's ant
// rewarded for reaching a goal on a circle of radius 2,
//   r = -(|x - g_x| + |y - g_y|) - 0.1 * sum(a^2)   (torso origin after the step, L1)
// with CSRO's contact cost 0 (cfrc_ext is 0 under MuJoCo >= 2.0) and no termination before the
// 200-step limit. Observation (29): qpos[0:15] (torso x, y, z, quaternion w x y z, 8 joint angles
// hip_1 ankle_1 ... hip_4 ankle_4) + qvel[0:14] (origin velocity in world, angular velocity in the
// torso frame, 8 joint rates). Actions follow MuJoCo's actuator order (hip_4, ankle_4, hip_1,
// ankle_1, hip_2, ankle_2, hip_3, ankle_3), which differs from the qpos order. Reset: qpos0 +
// U(-0.1, 0.1) on all 15 (the quaternion renormalised), qvel 0.1 N(0, 1). Tasks:
// envs/common/goal_tasks.hpp.
#pragma once

#include <vector>

#include "envs/env.hpp"
#include "envs/ode/ode_robot3d.hpp"

namespace csro::envs::ode {

class AntGoal {
 public:
  static constexpr std::string_view kName = "ant_goal";
  static constexpr std::string_view kBackend = "ode";
  static constexpr int kObsDim = 29;
  static constexpr int kActDim = 8;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 2;  // goal x, y (m)
  static constexpr int kQposDim = 15, kQvelDim = 14;
  static constexpr double kDt = 0.05;  // 5 MuJoCo steps of 0.01 s
  static constexpr double kCtrlCost = 0.1;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  AntGoal() : AntGoal(TaskFamily{}) {}
  explicit AntGoal(const TaskFamily& family, const Robot3dOptions& options = {});

  // The ant as numbers (spec 3.4): 9 ODE bodies (the *_leg capsules merged into the torso),
  // 13 MuJoCo bodies, 8 hinges in qpos order.
  static RobotSpec3d model();

  int task_count() const noexcept { return static_cast<int>(goals_.size() / 2); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&goals_[2 * static_cast<std::size_t>(task)], 2};
  }
  // Sets the goal and puts the ant back at qpos0 (rlkit's reset_task resets too).
  void set_task(int task) noexcept;
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { robot_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept;

  Robot3d& robot() noexcept { return robot_; }
  Obs observe() const noexcept;

 private:
  Robot3d robot_;
  std::vector<float> goals_;
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<AntGoal>);

}  // namespace csro::envs::ode
