// One 3D articulated robot (ant, humanoid) in its own ODE world (environments.md 7.3-7.5), driven
// and read in MuJoCo's generalized coordinates: a free root, then hinges in MuJoCo joint order.
//
// Construction: every ODE body starts unrotated (body axes = world axes at qpos0) with its
// position at its COM, so hinge zero angles are qpos0 and the MuJoCo frame origin of the root is
// COM + R (origin0 - com0). MuJoCo bodies rigidly welded to their parent (the ant's *_leg, the
// humanoid's feet) share their parent's ODE body; multi-dof MuJoCo joints are chains of hinges
// through one anchor with light dummy bodies in between, so angles, stops, springs and torques
// map 1:1. Masses and inertias come from the geoms with MuJoCo's density (ODE's capsule and
// sphere formulas are MuJoCo's). Every sub-step each hinge gets
//   tau = gear * ctrl - stiffness * q - damping * qdot   (dJointAddHingeTorque, child = body1)
// with the armature lumped into the hinge's child (spec 7.3 option B: I += a n n^T), or, with
// Armature::joint, tau = gear * ctrl - stiffness * q and armature and damping in an implicit
// joint-space row as in MuJoCo (see Armature). Joint stops and contacts are soft (ERP/CFM from
// MuJoCo's default solref 0.02, 1, see the .cpp). Contacts: a near callback over a simple space
// fills a fixed buffer; robot-floor always, robot-robot only with self_collision and never
// between MuJoCo parent and child. README_3d.md lists every approximation against MuJoCo with
// measurements.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace csro::envs::ode {

inline constexpr int kMaxOdeBodies3d = 24;  // dummies included
inline constexpr int kMaxMjBodies3d = 16;   // the world excluded
inline constexpr int kMaxHinges3d = 20;
inline constexpr int kMaxGeoms3d = 24;

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

// A collision/mass geom in world coordinates at qpos0: a sphere at a, or a capsule a -> b.
struct GeomSpec3d {
  bool sphere = false;
  Vec3 a, b;
  double radius = 0.0;
  int mj_body = 0;  // 0-based index among the MuJoCo bodies (MuJoCo body id - 1)
};

// A MuJoCo hinge in world coordinates at qpos0, MuJoCo joint order (qpos 7 + j).
struct HingeSpec3d {
  int child = 0;   // ODE body it moves (a dummy or a real body)
  int parent = 0;  // ODE body it hangs from
  Vec3 anchor, axis;
  double lo = 0.0, hi = 0.0;  // rad
  double stiffness = 0.0, damping = 0.0, armature = 0.0, gear = 0.0;
  int actuator = 0;  // the ctrl index driving it
};

// How MuJoCo's armature a (a joint-space inertia: it resists the joint's own rate) is carried
// over to maximal coordinates (spec 7.3).
enum class Armature {
  // spec 7.3 option B: I += a n n^T on the child, damping as an explicit torque. Cheap, but the
  // child's absolute rotation gets the inertia too: where a dwarfs the links (the ant, a = 1 vs
  // ~1e-3) a hip torque spins the torso instead of the thigh (README_3d.md).
  lumped,
  // MuJoCo's own model: per hinge, one implicit velocity row between child and parent (a 1-axis
  // dAMotor) whose force is -a (qdot' - qdot) / h - d qdot', qdot' the rate after the sub-step:
  // armature and damping as one soft constraint, a pair torque on the joint's rate only. One more
  // LCP row per hinge, so each sub-step costs more (ant: 1.5x).
  joint,
};

struct RobotSpec3d {
  int ode_body_count = 0;           // ODE body 0 is the root
  std::vector<int> mj_to_ode;       // ODE body of each MuJoCo body (0-based, world excluded)
  std::vector<HingeSpec3d> hinges;  // parents before children
  std::vector<GeomSpec3d> geoms;
  Vec3 root_origin;  // MuJoCo root frame origin at qpos0
  double density = 1000.0;
  double margin = 0.0;          // added to collision radii (MuJoCo rests ~ a margin up)
  double floor_friction = 1.0;  // mu of robot-floor contacts (max rule: floor and robot agree)
  bool self_collision = false;  // robot-robot contacts (frictionless, condim 1)
  double dummy_mass = 0.01, dummy_inertia = 1e-5;
  double contact_mass = 1.0;  // effective mass for the contact CFM (kg)
  int substeps = 20;
  double substep = 0.0025;  // s
  Armature armature = Armature::lumped;
  int actuator_count = 0;
};

// dWorldStep is the default (spec 7.4): armature lumped into light links gives inertia ratios of
// ~1000 (ant: 1 about the joint axis vs 3e-4 across it), which QuickStep's Gauss-Seidel does not
// converge on (measured on the lumped ant: with 30 iterations the zero-action ant twists its
// hips by 0.14 rad in one step and walks off; with 100 it is still asymmetric, and slower than
// dWorldStep). QuickStep
// also shuffles its rows with ODE's global dRand state, which other envs on other threads share,
// so it is not reproducible across instances; dWorldStep is deterministic.
enum class Solver {
  direct,  // dWorldStep: LCP by Dantzig, exact constraints, O(rows^3)
  quick,   // dWorldQuickStep: projected Gauss-Seidel, O(rows * iterations); for experiments only
};

struct Robot3dOptions {
  bool fixed_root = false;  // root kinematic at its qpos0 pose (the joint-level traces of spec 4.6)
  bool contacts = true;
  int substeps = 0;  // 0 = the spec's (and the sub-step is scaled to keep the control period)
  Solver solver = Solver::direct;
  int quick_iterations = 50;
  std::optional<Armature> armature;  // unset = the robot's (RobotSpec3d::armature)
};

class Robot3d {
 public:
  Robot3d(const RobotSpec3d& spec, const Robot3dOptions& options);
  ~Robot3d();
  Robot3d(Robot3d&&) noexcept;
  Robot3d& operator=(Robot3d&&) noexcept;

  const RobotSpec3d& spec() const noexcept;
  int qpos_dim() const noexcept;  // 7 + hinges
  int qvel_dim() const noexcept;  // 6 + hinges
  int mj_body_count() const noexcept;

  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept;
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept;
  // One control period; ctrl: one value per actuator, already clamped to its range.
  void step(std::span<const float> ctrl) noexcept;

  // MuJoCo body i (0-based, world excluded): mass, COM (xipos), inertia about the COM in world
  // axes (I_xx, I_yy, I_zz, I_xy, I_xz, I_yz; without lumped armature), angular velocity
  // (world) and COM velocity.
  double mj_mass(int i) const noexcept;
  void mj_body_kinematics(int i, double com[3], double inertia[6], double omega[3],
                          double vcom[3]) const noexcept;
  // sum m_i xipos_i / sum m_i over the MuJoCo bodies
  void mass_center(double out[3]) const noexcept;
  Vec3 root_origin() const noexcept;   // qpos[0:3] in double
  int contact_count() const noexcept;  // contact points made by the last sub-step
  double substep_seconds() const noexcept;
  int substeps() const noexcept;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace csro::envs::ode
