// Robot3d as the 3D tasks (envs/common/ant_goal.hpp, envs/common/humanoid_dir.hpp) drive it: the
// thread's ODE data made ready before every reset and step, the last controls kept for
// qfrc_actuator, and the MuJoCo readouts gym takes from mjData computed from ODE's bodies.
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "envs/ode/ode_robot3d.hpp"

namespace csro::envs::ode {

class TaskRobot3d : public Robot3d {
 public:
  static constexpr std::string_view kBackend = "ode";
  using Options = Robot3dOptions;

  TaskRobot3d(const RobotSpec3d& spec, const Options& options) : Robot3d(spec, options) {}

  // an episode's start: set_state (normalises the quaternion as MuJoCo's integrator does), controls
  // 0
  void reset(std::span<const float> qpos, std::span<const float> qvel) noexcept;
  // One control period; ctrl: one value per actuator, already in its box.
  void step(std::span<const float> ctrl) noexcept;

  std::array<double, 3> torso_origin() const noexcept;    // qpos[0:3] in double
  std::array<double, 2> mass_center_xy() const noexcept;  // of mass_center()
  // MuJoCo's cinert (10 per body) and cvel (6 per body) about c_root = the whole robot's COM
  // (spec 4.2), MuJoCo body order; row 0 (the world) is left as it is (zero).
  void com_blocks(std::span<double> cinert, std::span<double> cvel) const noexcept;
  // qfrc_actuator: gear * ctrl on each hinge's dof, 0 on the free joint's six
  void actuator_forces(std::span<double> qfrc) const noexcept;
  // cfrc_ext: zero, as MuJoCo >= 2.0 leaves it without mj_rnePostConstraint (CSRO parity)
  void external_forces(std::span<double> out) const noexcept;

 private:
  std::array<float, kMaxHinges3d> ctrl_{};  // the last step's controls
};

// The ant as numbers (spec 3.4): 9 ODE bodies (the *_leg capsules merged into the torso),
// 13 MuJoCo bodies, 8 hinges in qpos order.
class AntRobot final : public TaskRobot3d {
 public:
  explicit AntRobot(const Options& options = {}) : TaskRobot3d(spec(), options) {}
  static RobotSpec3d spec();
};

// The humanoid as numbers (spec 3.5): 13 MuJoCo bodies on 11 rigid ODE bodies (each foot
// welded to its shin) plus 7 dummies for the multi-dof joints, 17 hinges in qpos order.
class HumanoidRobot final : public TaskRobot3d {
 public:
  explicit HumanoidRobot(const Options& options = {}) : TaskRobot3d(spec(), options) {}
  static RobotSpec3d spec();
};

}  // namespace csro::envs::ode
