// Half-Cheetah-Vel on MuJoCo 2.2.2, the reference the Box2D/ODE ports are compared with
// (CSRO rlkit/envs/half_cheetah_vel.py; environments.md 2.2): gym's half-cheetah rewarded for
// running at a target velocity,
//   r = -|v - v*| - 0.05 * sum(a^2),   v = (qpos0_after - qpos0_before) / dt,   dt = 0.05 s,
// no termination before the 200-step limit. Observation (20): qpos[1:9], qvel[0:9], then the
// torso's xpos as gym's get_body_com reads it (MuJoCo's kinematics from the last mj_step's
// forward pass, which lags qpos by the final integration step). Reset: qpos0 + U(-0.1, 0.1),
// qvel 0.1 N(0, 1), in the Box2D env's draw order. Tasks: the Box2D env's table.
#pragma once

#include <vector>

#include "envs/env.hpp"
#include "envs/mujoco/sim.hpp"

namespace csro::envs::mujoco {

class HalfCheetahVel {
 public:
  static constexpr std::string_view kName = "cheetah_vel";
  static constexpr std::string_view kBackend = "mujoco";
  static constexpr int kObsDim = 20;
  static constexpr int kActDim = 6;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // the target velocity, m/s
  static constexpr int kQposDim = 9, kQvelDim = 9;
  static constexpr int kFrameSkip = 5;
  static constexpr double kCtrlCost = 0.5 * 1e-1;  // as the reference writes it
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  HalfCheetahVel() : HalfCheetahVel(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config)
  explicit HalfCheetahVel(const TaskFamily& family);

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

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { sim_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { sim_.set_state(qpos, qvel); }

  float target_velocity() const noexcept { return velocities_[static_cast<std::size_t>(task_)]; }
  double dt() const noexcept { return sim_.model()->opt.timestep * kFrameSkip; }
  Sim& sim() noexcept { return sim_; }
  Obs observe() const noexcept;

 private:
  Sim sim_;
  std::vector<float> velocities_;
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<HalfCheetahVel>);

}  // namespace csro::envs::mujoco
