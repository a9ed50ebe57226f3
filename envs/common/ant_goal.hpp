// Ant-Goal (CSRO rlkit/envs/ant_goal.py; environments.md 2.3, 3.4), once for every 3D backend:
// gym's ant rewarded for reaching a goal on a circle of radius 2,
//   r = -(|x - g_x| + |y - g_y|) - 0.1 * sum(a^2) - 0.5e-3 * sum(clip(cfrc_ext, -1, 1)^2),
// (x, y) = the torso origin after the step (gym's get_body_com), cfrc_ext = 0 on every backend
// (MuJoCo >= 2.0 leaves it without mj_rnePostConstraint: CSRO parity, spec 6), no termination
// before the 200-step limit. Observation (29): qpos[0:15] (torso x, y, z, quaternion w x y z,
// 8 joint angles hip_1 ankle_1 ... hip_4 ankle_4) + qvel[0:14] (origin velocity in world, angular
// velocity in the torso frame, 8 joint rates). Actions follow MuJoCo's actuator order (hip_4,
// ankle_4, hip_1, ankle_1, ...), which differs from the qpos order. Reset: qpos0 + U(-0.1, 0.1)
// on all 15 (the quaternion too: MuJoCo normalises it in its kinematics, ODE on set_state), then
// qvel 0.1 N(0, 1). set_task resets to qpos0 (rlkit's reset_task does). Tasks:
// envs/common/goal_tasks.hpp.
//
// Robot is a backend's ant (ode::AntRobot, mujoco::AntRobot), built from its Robot::Options:
// get_state/set_state (MuJoCo order, floats and its own Scalar), step(ctrl), torso_origin()
// (x, y, z in double) and external_forces(6 x kBodies cfrc_ext values).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/common/task_robot.hpp"
#include "envs/env.hpp"
#include "envs/planar/controls.hpp"

namespace csro::envs {

// What every backend's ant_goal shares (envs/robots.hpp): its config name, the learner's shape
// (spec 6.1) and how the report shows its tasks.
struct AntGoalSpec {
  static constexpr std::string_view kName = "ant_goal";
  static constexpr int kLatent = 20;
  static constexpr bool kNextObsInContext = false;
  static constexpr TaskScalar kTaskScalar = kFirstTaskParam;  // the goal's x
  static constexpr bool kContextFigure = false;
};

template <class Robot>
class AntGoalOn : public AntGoalSpec {
 public:
  static constexpr std::string_view kBackend = Robot::kBackend;
  static constexpr int kObsDim = 29;
  static constexpr int kActDim = 8;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 2;  // goal x, y (m)
  static constexpr int kQposDim = 15, kQvelDim = 14;
  static constexpr int kBodies = 14;  // MuJoCo bodies with the world (cfrc_ext rows)
  static constexpr double kCtrlCost = 0.1;
  static constexpr double kContactCost = 0.5 * 1e-3;
  static constexpr float kResetNoise = 0.1f;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;
  using Options = typename Robot::Options;
  using Scalar = RobotScalar<Robot>;
  using Qpos = std::array<Scalar, kQposDim>;
  using Qvel = std::array<Scalar, kQvelDim>;

  AntGoalOn() : AntGoalOn(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config); `options` is for tests and benchmarks.
  explicit AntGoalOn(const TaskFamily& family, const Options& options = {}) : robot_(options) {
    if (family.n_tasks < 1) throw std::invalid_argument("ant_goal: n_tasks must be at least 1");
    goals_ = ant_goals(family);
    set_task(0);
  }

  int task_count() const noexcept { return static_cast<int>(goals_.size() / 2); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&goals_[2 * static_cast<std::size_t>(task)], 2};
  }
  // Sets the goal and puts the ant back at qpos0 (rlkit's reset_task resets too).
  void set_task(int task) noexcept {
    task_ = task;
    steps_ = 0;
    start_episode(robot_, qpos0(), Qvel{});
  }

  Obs reset(UniformSource noise) noexcept {
    Qpos q = qpos0();
    Qvel v{};
    for (Scalar& x : q) x += uniform_noise(noise, -kResetNoise, kResetNoise);
    for (Scalar& x : v) x = 0.1f * normal_noise(noise);
    start_episode(robot_, q, v);
    steps_ = 0;
    return observe();
  }

  StepResult<kObsDim> step(const Act& action) noexcept {
    std::array<float, kActDim> ctrl{};
    const double ctrl_sq = controls_of<kActDim>(action, ctrl);
    robot_.step(ctrl);
    ++steps_;
    StepResult<kObsDim> out;
    out.obs = observe();
    const std::array<double, 3> p = robot_.torso_origin();
    const float* g = &goals_[2 * static_cast<std::size_t>(task_)];
    const double goal_reward = -(std::abs(p[0] - g[0]) + std::abs(p[1] - g[1]));
    std::array<double, 6 * kBodies> cfrc{};
    robot_.external_forces(cfrc);
    double contact_sq = 0.0;
    for (const double f : cfrc) {
      const double c = std::clamp(f, -1.0, 1.0);
      contact_sq += c * c;
    }
    out.reward = static_cast<float>(goal_reward - kCtrlCost * ctrl_sq - kContactCost * contact_sq);
    out.truncated = steps_ >= kMaxSteps;
    return out;
  }
  int steps() const noexcept { return steps_; }

  // PhysicsEnv: the generalized state (spec 4.1)
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
    robot_.get_state(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
    robot_.set_state(qpos, qvel);
  }

  Robot& robot() noexcept { return robot_; }
  const Robot& robot() const noexcept { return robot_; }

  Obs observe() const noexcept {
    std::array<float, kQposDim> q{};
    std::array<float, kQvelDim> v{};
    robot_.get_state(q, v);
    Obs obs;
    for (int i = 0; i < kQposDim; ++i) obs[i] = q[static_cast<std::size_t>(i)];
    for (int i = 0; i < kQvelDim; ++i) obs[kQposDim + i] = v[static_cast<std::size_t>(i)];
    return obs;
  }

  // qpos0: torso origin at (0, 0, 0.75) with every leg horizontal, identity quaternion, joints 0
  static Qpos qpos0() noexcept {
    Qpos q{};
    q[2] = static_cast<Scalar>(0.75);
    q[3] = 1;
    return q;
  }

 private:
  Robot robot_;
  std::vector<float> goals_;
  int task_ = 0;
  int steps_ = 0;
};

}  // namespace csro::envs
