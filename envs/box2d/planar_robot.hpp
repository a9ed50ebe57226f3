// One planar robot of planar_model.hpp built in its own b2World (environments.md 7.1-7.3, 7.5),
// driven and read in MuJoCo's generalized coordinates.
//
// Construction: every body starts unrotated at qpos0 with its Box2D origin at the MuJoCo frame
// origin (the joint anchor); each capsule is one rounded box; masses, COMs and inertias
// are set with b2MassData (Box2D's I is about the body origin); hinges are b2RevoluteJoints with
// limits and no motor. Torque control: every sub-step each hinge gets
//   tau = gear * ctrl - stiffness * q - damping * qdot   (MuJoCo sign)
// applied as +sigma*tau to the child and -sigma*tau to the parent (sigma = -axis_y). Armature is
// exact by default (a geared flywheel per hinge, see Armature). Contacts use MuJoCo's max rule
// for friction (a contact listener); hopper body-body contacts are frictionless. README.md lists
// every approximation against MuJoCo with measurements.
//
// set_state() teleports the bodies to a generalized state, drops every contact and makes the next
// sub-step start cold (no warm-start impulses), so what follows depends only on the state, the
// task and the controls, not on earlier episodes. After construction nothing here allocates:
// the constructor warms Box2D's pools (see warm_up in the .cpp).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string_view>

#include "envs/env.hpp"
#include "envs/planar/controls.hpp"
#include "envs/planar/planar_model.hpp"

class b2Body;
class b2World;

namespace csro::envs::box2d {

// How MuJoCo's joint armature (a rotor inertia on the *relative* joint rate) is modelled.
enum class Armature {
  // exact: per hinge a flywheel of inertia a pinned to the world and geared 1:1 to the hinge's
  // relative angle (b2GearJoint), so it adds exactly 1/2 a qdot^2 and no absolute inertia
  rotor,
  // spec 7.3 option B: a added to the child's moment of inertia (cheaper, couples the joints)
  lumped,
};

struct RobotOptions {
  Armature armature = Armature::rotor;
  bool fixed_root = false;  // torso welded to the world (the joint-level traces of spec 4.6)
  bool contacts = true;     // false: no collisions at all
  int substeps = 0;         // 0 = the model's; likewise the iteration counts
  int velocity_iterations = 0;
  int position_iterations = 0;
};

class PlanarRobot {
 public:
  static constexpr std::string_view kBackend = "box2d";
  using Options = RobotOptions;

  explicit PlanarRobot(const ModelSpec& model, const RobotOptions& options = {});
  ~PlanarRobot();
  PlanarRobot(PlanarRobot&&) noexcept;
  PlanarRobot& operator=(PlanarRobot&&) noexcept;

  const ModelSpec& model() const noexcept;
  int dof_count() const noexcept;
  int substeps() const noexcept;
  double substep_seconds() const noexcept;

  // New masses, inertias (through b2MassData), damping and friction; the pose is kept.
  void set_scale(const PhysicsScale& scale) noexcept;
  // qpos, qvel: dof_count() values each, MuJoCo order and signs.
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept;
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept;
  // One control period (frame_skip MuJoCo steps) of substeps() Box2D steps; ctrl: one value per
  // hinge, already clipped to [-1, 1].
  void step(std::span<const float> ctrl) noexcept;

  float root_x() const noexcept;  // qpos[0]
  int touching_contacts() const noexcept;
  float max_joint_gap() const noexcept;      // largest anchor separation over the hinges (m)
  b2World& world() noexcept;                 // for the raw-rate benchmark and tests
  const b2Body* body(int i) const noexcept;  // body i of the model (tests)

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace csro::envs::box2d
