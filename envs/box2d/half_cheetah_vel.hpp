// Half-Cheetah-Vel on Box2D (CSRO rlkit/envs/half_cheetah_vel.py; environments.md 2.2): gym's
// half-cheetah rewarded for running at a target velocity,
//   r = -|v - v*| - 0.05 * sum(a^2),   v = (x_after - x_before) / dt,   dt = 0.05 s,
// with no termination before the 200-step limit. Observation (20): qpos[1:9], qvel[0:9], then
// the torso frame origin (x, 0, z) as PEARL's cheetah appends it. Reset: qpos0 + U(-0.1, 0.1),
// qvel 0.1 N(0, 1). Tasks: v*_k on numpy linspace(1, 3, n_tasks) (the reference's default), or,
// with randomize, n_tasks draws of U(1, 3) from numpy's generator seeded with TaskFamily::seed
// (CSRO seeds 1337 there: set env.task_seed = 1337 to get its set).
#pragma once

#include <vector>

#include "envs/box2d/planar_robot.hpp"
#include "envs/env.hpp"

namespace csro::envs::box2d {

class HalfCheetahVel {
 public:
  static constexpr std::string_view kName = "cheetah_vel";
  static constexpr std::string_view kBackend = "box2d";
  static constexpr int kObsDim = 20;
  static constexpr int kActDim = 6;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // the target velocity, m/s
  static constexpr int kQposDim = kCheetah.dof_count(), kQvelDim = kQposDim;
  static constexpr double kCtrlCost = 0.5 * 1e-1;  // as the reference writes it
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  HalfCheetahVel() : HalfCheetahVel(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config); `options` is for tests and benchmarks.
  explicit HalfCheetahVel(const TaskFamily& family, const RobotOptions& options = {});

  int task_count() const noexcept { return static_cast<int>(velocities_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&velocities_[static_cast<std::size_t>(task)], 1};
  }
  // Sets the target and puts the robot back at qpos0 (rlkit's reset_task resets too).
  void set_task(int task) noexcept;
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }

  // PhysicsEnv: the generalized state (spec 4.1), kQposDim = kQvelDim values each
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { robot_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { robot_.set_state(qpos, qvel); }

  float target_velocity() const noexcept { return velocities_[static_cast<std::size_t>(task_)]; }
  PlanarRobot& robot() noexcept { return robot_; }
  Obs observe() const noexcept;

 private:
  PlanarRobot robot_;
  std::vector<float> velocities_;
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<HalfCheetahVel>);

}  // namespace csro::envs::box2d
