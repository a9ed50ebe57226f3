// One planar robot of planar_model.hpp built in its own ODE 0.16 world (environments.md 7.1,
// 7.3-7.5), driven and read in MuJoCo's generalized coordinates; the ODE twin of
// box2d::PlanarRobot with the same public interface.
//
// Construction: MuJoCo (x, z) is ODE (x, y); no force leaves the plane z = 0 and the hinges hold
// the bodies to each other in it (no Plane2D joints, see the .cpp), and every body is
// re-projected onto the plane after every sub-step; ODE bodies sit at their COM with the
// capsules as offset dCapsule geoms; hinges (axis +z, so the engine angle is sigma * q with
// sigma = -axis_y) at the MuJoCo frame origins with soft stops (MuJoCo's solref recipe of spec
// 7.4). Torque control: every sub-step each hinge gets dJointAddHingeTorque(sigma * tau),
//   tau = gear * ctrl - stiffness * q - damping * qdot   (MuJoCo sign).
// Armature is lumped into the child's inertia (spec 7.3 option B, see README_planar.md).
// Contacts: a near callback into a fixed buffer, MuJoCo's allowed pairs, max friction rule,
// soft normal (MuJoCo's default solref), frictionless hopper body-body pairs. Stepping:
// dWorldStep (direct LCP), 20 x 2.5 ms (cheetah) or 8 x 2 ms (hopper, walker) per control period.
//
// set_state() teleports the bodies; dWorldStep keeps no warm-start state, so what follows depends
// only on the state, the task and the controls. After construction nothing here allocates (the
// constructor reserves ODE's step memory and warms its contact group; see the .cpp).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string_view>

#include <ode/common.h>

#include "envs/env.hpp"
#include "envs/planar/controls.hpp"
#include "envs/planar/planar_model.hpp"

namespace csro::envs::ode {

struct RobotOptions {
  bool fixed_root = false;  // torso welded to the world (the joint-level traces of spec 4.6)
  bool contacts = true;     // false: no collisions at all
  int substeps = 0;         // 0 = default_substeps(model)
};

// Sub-steps per control period (spec 7.5): cheetah 20 x 2.5 ms, hopper and walker 8 x 2 ms.
int default_substeps(const ModelSpec& model) noexcept;

class PlanarRobot {
 public:
  static constexpr std::string_view kBackend = "ode";
  using Options = RobotOptions;
  static constexpr int kMaxContacts = 32;  // the contact buffer (per sub-step)

  explicit PlanarRobot(const ModelSpec& model, const RobotOptions& options = {});
  ~PlanarRobot();
  PlanarRobot(PlanarRobot&&) noexcept;
  PlanarRobot& operator=(PlanarRobot&&) noexcept;

  const ModelSpec& model() const noexcept;
  int dof_count() const noexcept;
  int substeps() const noexcept;
  double substep_seconds() const noexcept;

  // New masses, inertias, damping and friction (and the soft constraints that depend on the
  // masses); the pose is kept.
  void set_scale(const PhysicsScale& scale) noexcept;
  // qpos, qvel: dof_count() values each, MuJoCo order and signs.
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept;
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept;
  // One control period (frame_skip MuJoCo steps) of substeps() dWorldStep calls; ctrl: one value
  // per hinge, already clipped to [-1, 1].
  void step(std::span<const float> ctrl) noexcept;

  float root_x() const noexcept;  // qpos[0]
  // contacts made in the last sub-step, and the friction coefficient each one used
  int touching_contacts() const noexcept;
  float contact_friction(int k) const noexcept;
  float max_joint_gap() const noexcept;      // largest anchor separation over the hinges (m)
  dWorldID world() noexcept;                 // for tests
  dBodyID body(int i) const noexcept;        // body i of the model (tests)
  dJointID hinge(int joint) const noexcept;  // the hinge of body joint + 1 (tests)

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace csro::envs::ode
