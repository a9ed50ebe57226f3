// Humanoid-Dir on ODE (CSRO rlkit/envs/humanoid_dir.py; environments.md 2.4, 3.5, 4.2, 7.4):
// gym's humanoid rewarded for moving its centre of mass along a direction theta*,
//   r = 0.25 ((c_after - c_before) . (cos theta*, sin theta*)) / 0.003 - 0.1 sum(ctrl^2) + 5
// (c = mass-weighted mean of the 13 body COMs, xy; 0.003 is MuJoCo's timestep as the reference
// writes it; impact cost 0 since cfrc_ext = 0), done when the torso height leaves (1, 2).
// ctrl = 0.4 a (env box [-0.4, 0.4]). Observation (376): qpos[2:24] (22), qvel (23), cinert
// (14 x 10), cvel (14 x 6), qfrc_actuator (23), cfrc_ext (14 x 6, zeros), MuJoCo body order with
// the world's rows zero (spec 4.2). Reset: qpos0 + U(-0.01, 0.01) on all 24 (quaternion
// renormalised), qvel U(-0.01, 0.01). set_task only sets the direction (the reference's
// reset_task does not reset). Tasks: envs/common/goal_tasks.hpp.
#pragma once

#include <vector>

#include "envs/env.hpp"
#include "envs/ode/ode_robot3d.hpp"

namespace csro::envs::ode {

class HumanoidDir {
 public:
  static constexpr std::string_view kName = "humanoid_dir";
  static constexpr std::string_view kBackend = "ode";
  static constexpr int kObsDim = 376;
  static constexpr int kActDim = 17;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // direction, rad
  static constexpr int kQposDim = 24, kQvelDim = 23;
  static constexpr int kBodies = 13;        // MuJoCo bodies without the world
  static constexpr double kDt = 0.015;      // 5 MuJoCo steps of 0.003 s
  static constexpr double kTimestep = 0.003;
  static constexpr float kCtrlRange = 0.4f;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  HumanoidDir() : HumanoidDir(TaskFamily{}) {}
  explicit HumanoidDir(const TaskFamily& family, const Robot3dOptions& options = {});

  // The humanoid as numbers (spec 3.5): 13 MuJoCo bodies on 11 rigid ODE bodies (each foot
  // welded to its shin) plus 7 dummies for the multi-dof joints, 17 hinges in qpos order.
  static RobotSpec3d model();

  int task_count() const noexcept { return static_cast<int>(directions_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&directions_[static_cast<std::size_t>(task)], 1};
  }
  void set_task(int task) noexcept { task_ = task; }
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { robot_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { robot_.set_state(qpos, qvel); }

  Robot3d& robot() noexcept { return robot_; }
  Obs observe() const noexcept;

 private:
  Robot3d robot_;
  std::vector<float> directions_;
  std::array<float, kActDim> ctrl_{};  // the last step's controls (qfrc_actuator)
  int task_ = 0;
  int steps_ = 0;
};

static_assert(PhysicsEnv<HumanoidDir>);

}  // namespace csro::envs::ode
