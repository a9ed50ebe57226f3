// The MuJoCo backend's robots for the engine-neutral tasks (envs/planar/, envs/common/ant_goal.hpp,
// envs/common/humanoid_dir.hpp): one Sim each, driven and read in its own generalized coordinates
// and doubles (Scalar), with the readouts gym takes straight from mjData after do_simulation. The
// task logic (observation, reward, termination, reset noise, tasks) lives in the templates.
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "envs/mujoco/models.hpp"
#include "envs/mujoco/sim.hpp"
#include "envs/planar/planar_model.hpp"

namespace csro::envs::mujoco {

// What every MuJoCo robot shares: the Sim, gym's reset and set_state, and a control period of
// frame_skip mj_step calls with d->ctrl = ctrl (rlkit's scaled action, not times gear).
class SimRobot {
 public:
  static constexpr std::string_view kBackend = "mujoco";
  using Scalar = double;
  struct Options {};

  // Compiles `robot`'s model; a model without nq/nv/nu dofs/actuators throws std::logic_error.
  SimRobot(Robot robot, int nq, int nv, int nu, int frame_skip);

  // gym's reset (mj_resetData, write, mj_forward) and set_state (time and ctrl stay)
  void reset(std::span<const double> qpos, std::span<const double> qvel) noexcept {
    sim_.reset(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
    sim_.set_state(qpos, qvel);
  }
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
    sim_.get_state(qpos, qvel);
  }
  void get_state(std::span<double> qpos, std::span<double> qvel) const noexcept;
  // ctrl: one value per actuator, already in its box
  void step(std::span<const float> ctrl) noexcept;

  Sim& sim() noexcept { return sim_; }
  const Sim& sim() const noexcept { return sim_; }

 protected:
  Sim sim_;
  int frame_skip_;
};

// half_cheetah, hopper or walker2d, chosen by the planar ModelSpec it stands for.
class PlanarRobot : public SimRobot {
 public:
  explicit PlanarRobot(const ModelSpec& model, const Options& options = {});

  // rand_param_envs: the task's multipliers on the nominal body_mass, body_inertia[1] (I_yy),
  // dof_damping and geom_friction[0], written into the compiled model (no recompile).
  void set_scale(const PhysicsScale& scale) noexcept;
  double root_x() const noexcept { return sim_.data()->qpos[0]; }
  // get_body_com("torso"): xpos of the last forward pass (lags qpos by one integration step)
  std::array<float, 3> torso_xpos() const noexcept;

 private:
  const ModelSpec* model_;
};

// The ant (spec 3.4): 15 qpos, 14 qvel, 8 actuators, 14 bodies with the world.
class AntRobot : public SimRobot {
 public:
  explicit AntRobot(const Options& options = {});
  // the torso's xpos after the step, as gym's get_body_com reads it
  std::array<double, 3> torso_origin() const noexcept;
  // cfrc_ext, 6 per body (world included); 0 here: mj_rnePostConstraint is never called
  void external_forces(std::span<double> out) const noexcept;
};

// The humanoid (spec 3.5): 24 qpos, 23 qvel, 17 actuators, 14 bodies with the world.
class HumanoidRobot : public SimRobot {
 public:
  explicit HumanoidRobot(const Options& options = {});
  // sum(m_i xipos_i) / sum(m_i), x and y
  std::array<double, 2> mass_center_xy() const noexcept;
  // cinert (10 per body) and cvel (6 per body), world row included, from the last forward pass
  void com_blocks(std::span<double> cinert, std::span<double> cvel) const noexcept;
  void actuator_forces(std::span<double> qfrc) const noexcept;  // qfrc_actuator, nv values
  void external_forces(std::span<double> out) const noexcept;   // cfrc_ext (0, as the ant's)
};

}  // namespace csro::envs::mujoco
