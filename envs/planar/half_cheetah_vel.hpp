// Half-Cheetah-Vel (CSRO rlkit/envs/half_cheetah_vel.py; environments.md 2.2), once for every
// physics backend: gym's half-cheetah rewarded for running at a target velocity,
//   r = -|v - v*| - 0.05 * sum(a^2),   v = (x_after - x_before) / dt,   dt = 0.05 s,
// with no termination before the 200-step limit. Observation (20): qpos[1:9], qvel[0:9], then
// the torso frame origin (x, 0, z) as PEARL's cheetah appends it. Reset: qpos0 + U(-0.1, 0.1),
// qvel 0.1 N(0, 1). Tasks: v*_k on numpy linspace(1, 3, n_tasks) (the reference's default), or,
// with randomize, n_tasks draws of U(1, 3) from numpy's generator seeded with TaskFamily::seed
// (CSRO seeds 1337 there: set env.task_seed = 1337 to get its set).
//
// Robot is a backend's planar robot (box2d::PlanarRobot, ode::PlanarRobot, mujoco::PlanarRobot):
// built from a ModelSpec and its Robot::Options, driven and read in MuJoCo's generalized
// coordinates (envs/common/task_robot.hpp: its state scalar and episode start). The torso origin
// of obs[17:20] is the robot's torso_xpos() where it has one (MuJoCo: gym reads mjData's xpos,
// from the last mj_step's forward pass, which lags qpos by the final integration step), else the
// exact frame origin from qpos.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "envs/common/numpy_random.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/common/task_robot.hpp"
#include "envs/env.hpp"
#include "envs/planar/controls.hpp"
#include "envs/planar/planar_model.hpp"

namespace csro::envs {

// What every backend's cheetah_vel shares (envs/robots.hpp): its config name, the learner's shape
// (spec 6.1) and how the report shows its tasks.
struct CheetahVelSpec {
  static constexpr std::string_view kName = "cheetah_vel";
  static constexpr int kLatent = 20;
  static constexpr bool kNextObsInContext = false;
  static constexpr TaskScalar kTaskScalar = kFirstTaskParam;  // the target velocity
  static constexpr bool kContextFigure = false;
};

template <class Robot>
class HalfCheetahVelOn : public CheetahVelSpec {
 public:
  static constexpr std::string_view kBackend = Robot::kBackend;
  static constexpr int kObsDim = 20;
  static constexpr int kActDim = 6;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // the target velocity, m/s
  static constexpr int kQposDim = kCheetah.dof_count(), kQvelDim = kQposDim;
  static constexpr double kCtrlCost = 0.5 * 1e-1;  // as the reference writes it
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;
  using Options = typename Robot::Options;
  using State = std::array<RobotScalar<Robot>, kQposDim>;
  static_assert(kQposDim == 9 && kCheetah.joint_count() == kActDim);

  HalfCheetahVelOn() : HalfCheetahVelOn(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config); `options` is for tests and benchmarks.
  explicit HalfCheetahVelOn(const TaskFamily& family, const Options& options = {})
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

  int task_count() const noexcept { return static_cast<int>(velocities_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&velocities_[static_cast<std::size_t>(task)], 1};
  }
  // Sets the target and puts the robot back at qpos0 (rlkit's reset_task resets too).
  void set_task(int task) noexcept {
    task_ = task;
    steps_ = 0;
    start_episode(robot_, State{}, State{});
  }

  Obs reset(UniformSource noise) noexcept {
    State qpos{}, qvel{};
    for (auto& q : qpos) q = uniform_noise(noise, -0.1f, 0.1f);
    for (auto& v : qvel) v = 0.1f * normal_noise(noise);
    start_episode(robot_, qpos, qvel);
    steps_ = 0;
    return observe();
  }

  StepResult<kObsDim> step(const Act& action) noexcept {
    std::array<float, kActDim> ctrl{};
    const double ctrl_sq = controls_of<kActDim>(action, ctrl);
    const double x_before = robot_.root_x();
    robot_.step(ctrl);
    ++steps_;
    StepResult<kObsDim> out;
    out.obs = observe();
    const double v = (static_cast<double>(robot_.root_x()) - x_before) / kCheetah.control_dt();
    out.reward = static_cast<float>(-std::abs(v - target_velocity()) - kCtrlCost * ctrl_sq);
    out.truncated = steps_ >= kMaxSteps;
    return out;
  }
  int steps() const noexcept { return steps_; }

  // PhysicsEnv: the generalized state (spec 4.1), kQposDim = kQvelDim values each
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
    robot_.get_state(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
    robot_.set_state(qpos, qvel);
  }

  float target_velocity() const noexcept { return velocities_[static_cast<std::size_t>(task_)]; }
  Robot& robot() noexcept { return robot_; }
  const Robot& robot() const noexcept { return robot_; }

  Obs observe() const noexcept {
    std::array<float, kQposDim> qpos{}, qvel{};
    robot_.get_state(qpos, qvel);
    Obs obs;
    for (int i = 0; i < 8; ++i) obs[i] = qpos[static_cast<std::size_t>(i + 1)];
    for (int i = 0; i < 9; ++i) obs[8 + i] = qvel[static_cast<std::size_t>(i)];
    // get_body_com("torso"): the backend's readout, or the frame origin (rootx, 0, 0.7 + rootz)
    if constexpr (requires { robot_.torso_xpos(); }) {
      const std::array<float, 3> p = robot_.torso_xpos();
      for (int i = 0; i < 3; ++i) obs[17 + i] = p[static_cast<std::size_t>(i)];
    } else {
      obs[17] = qpos[0];
      obs[18] = 0.0f;
      obs[19] = qpos[1] + kCheetah.root_z_ref;
    }
    return obs;
  }

 private:
  Robot robot_;
  std::vector<float> velocities_;
  int task_ = 0;
  int steps_ = 0;
};

}  // namespace csro::envs
