#include "envs/ode/planar_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <ode/ode.h>

#include "envs/ode/ode_init.hpp"

namespace csro::envs::ode {
namespace {

constexpr int kMaxGeoms = 2;  // capsules per body
constexpr int kPointsPerPair = 4;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kGlobalErp = 0.2, kGlobalCfm = 1e-5;  // spec 7.4

// MuJoCo's default soft constraint, solref (tau, zeta) = (0.02, 1), solimp d = d_max = 0.95
// (spec 4.4): k = d / (d_max^2 tau^2 zeta^2), b = 2 / (d_max tau), per unit effective mass.
constexpr double kTau = 0.02, kZeta = 1.0, kImp = 0.95;
constexpr double kSoftK = kImp / (kImp * kImp * kTau * kTau * kZeta * kZeta),
                 kSoftB = 2.0 / (kImp * kTau);

// ODE's ERP/CFM of a spring-damper (k_p, k_d) at step h (ODE manual): ERP = h k_p / (h k_p + k_d),
// CFM = 1 / (h k_p + k_d).
struct Soft {
  double erp, cfm;
};
Soft spring_damper(double h, double kp, double kd) {
  return {h * kp / (h * kp + kd), 1.0 / (h * kp + kd)};
}

// Contacts and stops: spec 7.4's recipe, k_p = m_eff k, k_d = m_eff b (m_eff: the row's effective
// mass or inertia). This is MuJoCo's transient (how far a limit is overrun when hit at speed);
// MuJoCo's steady overrun under a held torque is ~19x smaller (its impedance passes only
// (1 - d) of the load to the spring). A spring stiffened to match that statics (tried:
// k_p = m_eff k d / (1 - d), critically damped) lost on 3 of the 4 limit-bound trace entries of
// spec 4.6 (README_planar.md), so the plain recipe stays.
Soft mujoco_soft(double h, double m_eff) {
  return spring_damper(h, m_eff * kSoftK, m_eff * kSoftB);
}

// the z-rotation of a quaternion that should be one (w, 0, 0, z)
double yaw_of(const dReal* q) {
  return 2.0 * std::atan2(q[3], q[0]);
}

}  // namespace

int default_substeps(const ModelSpec& model) noexcept {
  // spec 7.5: h 2.5 ms for the cheetah's 50 ms period, 2 ms for the hopper/walker's 16 ms
  const double h = model.control_dt() > 0.03 ? 0.0025 : 0.002;
  return static_cast<int>(std::lround(model.control_dt() / h));
}

struct PlanarRobot::World {
  ModelSpec model;
  int substeps = 0;
  double h = 0.0;
  bool fixed_root = false, contacts = true;

  WorldThreading threading;  // destroyed after the world (see ode_init.hpp)
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;
  dGeomID floor = nullptr;
  std::array<dBodyID, kMaxBodies> body{};
  std::array<std::array<dGeomID, kMaxGeoms>, kMaxBodies> geom{};
  std::array<dJointID, kMaxBodies> hinge{};

  // body i's hinge (i >= 1): sign and the torque law's current coefficients
  std::array<double, kMaxBodies> sigma{}, stiffness{}, damping{}, gear{};
  // continuous body angles (ODE's quaternion wraps at pi; MuJoCo's rooty does not)
  std::array<double, kMaxBodies> theta{};
  // geometry at qpos0 in ODE (x, y): body frame origins and COMs relative to the origin
  std::array<std::array<double, 2>, kMaxBodies> origin0{}, com_local{};
  // current sliding friction: [0] the floor, [1 + i] body i's capsules
  std::array<float, kMaxBodies + 1> friction{};
  // which body pairs collide (MuJoCo's contype/conaffinity and parent-child exclusion)
  std::array<std::array<bool, kMaxBodies>, kMaxBodies> collide{};
  Soft contact_soft{};

  std::array<dContact, kMaxContacts> contact{};
  std::array<float, kMaxContacts> contact_mu{};
  int contact_count = 0;

  ~World() {
    if (contact_group) dJointGroupDestroy(contact_group);
    if (space) dSpaceDestroy(space);  // destroys its geoms (cleanup mode on)
    if (world) dWorldDestroy(world);  // destroys the bodies and joints
  }

  void build();
  void apply_torques(std::span<const float> ctrl);
  void collide_all();
  void project();
  static void near(void* data, dGeomID a, dGeomID b);
};

void PlanarRobot::World::build() {
  world = dWorldCreate();
  threading.attach(world);
  dWorldSetGravity(world, 0, -9.81, 0);
  dWorldSetERP(world, kGlobalErp);
  dWorldSetCFM(world, kGlobalCfm);
  dWorldSetAutoDisableFlag(world, 0);
  // reserve the stepper's working memory once (the largest island: every body, hinge
  // and a full contact buffer needs well under this), so no step reallocates it
  dWorldStepReserveInfo reserve{};
  reserve.struct_size = sizeof reserve;
  reserve.reserve_factor = 2.0f;
  reserve.reserve_minimum = 1u << 20;
  dWorldSetStepMemoryReservationPolicy(world, &reserve);

  // a simple space: at most 9 geoms, so O(n^2) AABB tests cost nothing, and it never allocates
  space = dSimpleSpaceCreate(nullptr);
  contact_group = dJointGroupCreate(0);
  floor = dCreatePlane(space, 0, 1, 0, 0);  // y = 0, normal +y
  dGeomSetData(floor, nullptr);

  for (int i = 0; i < model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const BodySpec& s = model.bodies[u];
    origin0[u] = {s.origin_x, s.origin_z};
    com_local[u] = {static_cast<double>(s.com_x) - s.origin_x,
                    static_cast<double>(s.com_z) - s.origin_z};
    dBodyID b = dBodyCreate(world);
    body[u] = b;
    dBodySetPosition(b, s.com_x, s.com_z, 0);  // ODE bodies sit at their COM
    dBodySetAutoDisableFlag(b, 0);
    for (int c = 0; c < s.capsule_count; ++c) {
      const CapsuleSpec& cap = s.capsules[static_cast<std::size_t>(c)];
      const double dx = static_cast<double>(cap.x1) - cap.x0,
                   dy = static_cast<double>(cap.z1) - cap.z0;
      dGeomID g = dCreateCapsule(space, cap.radius, std::hypot(dx, dy));
      dGeomSetBody(g, b);
      // geom data: 1 + 2 * body + capsule (0 is the floor)
      dGeomSetData(g, reinterpret_cast<void*>(static_cast<std::intptr_t>(1 + 2 * i + c)));
      dGeomSetOffsetPosition(g, 0.5 * (cap.x0 + cap.x1) - s.com_x,
                             0.5 * (cap.z0 + cap.z1) - s.com_z, 0);
      dMatrix3 r;
      dRFromZAxis(r, dx, dy, 0);  // the capsule's axis is its local z
      dGeomSetOffsetRotation(g, r);
      geom[u][static_cast<std::size_t>(c)] = g;
    }
    // No Plane2D joints: nothing pushes out of the plane (gravity, hinge torques, contact
    // normals and the one friction direction all lie in it; isotropic inertias, so no
    // gyroscopic torque), and the hinges already hold each child's z and tilts to its parent.
    // Plane2D's 3 rows per body only duplicated those (51 instead of 30 equality rows on the
    // cheetah, and dWorldStep's factorisation is cubic in them); the rows out of the plane
    // decouple exactly from those in it, so the in-plane motion is the same to rounding
    // (README_planar.md, "Speed"). project() still removes any drift after each sub-step.
    if (i == 0 && fixed_root) dBodySetKinematic(b);  // welded: infinite mass, zero velocity
    if (i == 0) continue;
    // the hinge at the child's origin, axis +z: engine relative angle = sigma * q (spec 7.1)
    const double sg = -s.axis_y;
    sigma[u] = sg;
    stiffness[u] = s.stiffness;
    gear[u] = s.gear;
    dJointID j = dJointCreateHinge(world, nullptr);
    dJointAttach(j, b, body[static_cast<std::size_t>(s.parent)]);  // body1 = child
    dJointSetHingeAnchor(j, s.origin_x, s.origin_z, 0);
    dJointSetHingeAxis(j, 0, 0, 1);  // zero angle = the unrotated build pose
    dJointSetHingeParam(j, dParamLoStop, sg > 0 ? s.range_lo : -s.range_hi);
    dJointSetHingeParam(j, dParamHiStop, sg > 0 ? s.range_hi : -s.range_lo);
    dJointSetHingeParam(j, dParamBounce, 0);
    hinge[u] = j;
  }

  // MuJoCo's pairs: every body with the floor; the hopper also body-body except parent-child
  for (int a = 0; a < model.body_count; ++a)
    for (int b = 0; b < model.body_count; ++b) {
      const int pa = model.bodies[static_cast<std::size_t>(a)].parent;
      const int pb = model.bodies[static_cast<std::size_t>(b)].parent;
      collide[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] =
          model.self_collision && a != b && pa != b && pb != a;
    }
}

void PlanarRobot::World::apply_torques(std::span<const float> ctrl) {
  for (int i = 1; i < model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto p = static_cast<std::size_t>(model.bodies[u].parent);
    const double sg = sigma[u];
    const double q = sg * (theta[u] - theta[p]);
    const double qd = sg * (dBodyGetAngularVel(body[u])[2] - dBodyGetAngularVel(body[p])[2]);
    const double tau = gear[u] * ctrl[u - 1] - stiffness[u] * q - damping[u] * qd;
    dJointAddHingeTorque(hinge[u], sg * tau);  // +sg*tau on the child, -sg*tau on the parent
  }
}

void PlanarRobot::World::near(void* data, dGeomID a, dGeomID b) {
  World& w = *static_cast<World*>(data);
  const auto ia = reinterpret_cast<std::intptr_t>(dGeomGetData(a));
  const auto ib = reinterpret_cast<std::intptr_t>(dGeomGetData(b));
  const bool with_floor = ia == 0 || ib == 0;
  if (!with_floor &&
      !w.collide[static_cast<std::size_t>((ia - 1) / 2)][static_cast<std::size_t>((ib - 1) / 2)])
    return;
  const int room = std::min(kPointsPerPair, kMaxContacts - w.contact_count);
  if (room <= 0) return;
  auto mu_of = [&](std::intptr_t id) {
    return id == 0 ? w.friction[0] : w.friction[static_cast<std::size_t>(1 + (id - 1) / 2)];
  };
  // MuJoCo: mu = max of the two geoms; the hopper's body-body geoms are condim 1 (no friction)
  const float mu = with_floor ? std::max(mu_of(ia), mu_of(ib)) : 0.0f;
  dContact* out = &w.contact[static_cast<std::size_t>(w.contact_count)];
  const int n = dCollide(a, b, room, &out->geom, sizeof(dContact));
  for (int k = 0; k < n; ++k) {
    dContact& c = out[k];
    const dReal* nrm = c.geom.normal;
    // one friction direction, in the plane (nothing moves out of it)
    c.surface.mode =
        dContactApprox1 | dContactSoftERP | dContactSoftCFM | dContactMu2 | dContactFDir1;
    c.surface.mu = mu;
    c.surface.mu2 = 0;
    c.surface.bounce = 0;
    c.surface.soft_erp = w.contact_soft.erp;
    c.surface.soft_cfm = w.contact_soft.cfm;
    c.fdir1[0] = nrm[1];
    c.fdir1[1] = -nrm[0];
    c.fdir1[2] = 0;
    dJointID j = dJointCreateContact(w.world, w.contact_group, &c);
    dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
    w.contact_mu[static_cast<std::size_t>(w.contact_count + k)] = mu;
  }
  w.contact_count += n;
}

void PlanarRobot::World::collide_all() {
  contact_count = 0;
  if (contacts) dSpaceCollide(space, this, &World::near);
}

// Nothing drives the bodies out of the plane, but rounding lets positions and orientations drift:
// put every body back on z = 0 with a pure z rotation, and track its continuous angle.
void PlanarRobot::World::project() {
  for (int i = 0; i < model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    dBodyID b = body[u];
    const dReal* p = dBodyGetPosition(b);
    dBodySetPosition(b, p[0], p[1], 0);
    const dReal* v = dBodyGetLinearVel(b);
    dBodySetLinearVel(b, v[0], v[1], 0);
    const dReal* om = dBodyGetAngularVel(b);
    dBodySetAngularVel(b, 0, 0, om[2]);
    const double raw = yaw_of(dBodyGetQuaternion(b));
    theta[u] += std::remainder(raw - theta[u], kTwoPi);
    const dQuaternion q = {std::cos(0.5 * theta[u]), 0, 0, std::sin(0.5 * theta[u])};
    dBodySetQuaternion(b, q);
  }
}

PlanarRobot::PlanarRobot(const ModelSpec& model, const RobotOptions& options)
    : w_(std::make_unique<World>()) {
  ensure_ode_ready();
  World& w = *w_;
  w.model = model;
  w.substeps = options.substeps > 0 ? options.substeps : default_substeps(model);
  w.h = model.control_dt() / w.substeps;
  w.fixed_root = options.fixed_root;
  w.contacts = options.contacts;
  w.build();
  set_scale(PhysicsScale::nominal());

  // warm ODE's memory: the contact group's arena with a full buffer of (unattached, so inert)
  // contact joints, the stepper's working memory by the reservation in build(); then swing the
  // joints between their limits from qpos0. Later steps stay below these high-water marks.
  dContact dummy{};
  for (int k = 0; k < kMaxContacts; ++k) dJointCreateContact(w.world, w.contact_group, &dummy);
  dJointGroupEmpty(w.contact_group);
  std::array<float, kMaxDofs> qpos{}, qvel{};
  std::array<float, kMaxJoints> ctrl{};
  const auto n = static_cast<std::size_t>(dof_count());
  qpos[1] = model.bodies[0].origin_z - model.root_z_ref;
  set_state({qpos.data(), n}, {qvel.data(), n});
  for (int t = 0; t < 20; ++t) {
    ctrl.fill((t / 5) % 2 == 0 ? 1.0f : -1.0f);
    step({ctrl.data(), static_cast<std::size_t>(model.joint_count())});
  }
  qvel.fill(0.0f);
  set_state({qpos.data(), n}, {qvel.data(), n});
}

PlanarRobot::~PlanarRobot() = default;
PlanarRobot::PlanarRobot(PlanarRobot&&) noexcept = default;
PlanarRobot& PlanarRobot::operator=(PlanarRobot&&) noexcept = default;

const ModelSpec& PlanarRobot::model() const noexcept {
  return w_->model;
}
int PlanarRobot::dof_count() const noexcept {
  return w_->model.dof_count();
}
int PlanarRobot::substeps() const noexcept {
  return w_->substeps;
}
double PlanarRobot::substep_seconds() const noexcept {
  return w_->h;
}
dWorldID PlanarRobot::world() noexcept {
  return w_->world;
}
dBodyID PlanarRobot::body(int i) const noexcept {
  return w_->body[static_cast<std::size_t>(i)];
}
dJointID PlanarRobot::hinge(int joint) const noexcept {
  return w_->hinge[static_cast<std::size_t>(joint + 1)];
}

void PlanarRobot::set_scale(const PhysicsScale& scale) noexcept {
  World& w = *w_;
  const ModelSpec& m = w.model;
  w.friction[0] = m.floor_friction * scale.friction[0];
  std::array<double, kMaxBodies> mass{}, inertia{};
  double total = 0.0;
  for (int i = 0; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const BodySpec& s = m.bodies[u];
    mass[u] = static_cast<double>(s.mass) * scale.mass[u];
    // spec 7.3 option B: the hinge's armature joins the child's own inertia
    inertia[u] = static_cast<double>(s.inertia) * scale.inertia[u] + (i > 0 ? s.armature : 0.0f);
    total += mass[u];
    // the tilt inertias are never excited (planar motion); isotropic keeps the mass matrix well
    // scaled and the motion free of gyroscopic torques
    dMass md;
    dMassSetParameters(&md, mass[u], 0, 0, 0, inertia[u], inertia[u], inertia[u], 0, 0, 0);
    // a welded torso stays kinematic (dBodySetMass would give it a finite mass again)
    if (i > 0 || !w.fixed_root) dBodySetMass(w.body[u], &md);
    w.friction[u + 1] = s.capsules[0].friction * scale.friction[u + 1];
    if (i > 0) w.damping[u] = static_cast<double>(s.damping) * scale.damping[u - 1];
  }
  // a contact's effective mass: half the robot (each of ~2 supporting contacts carries half of
  // it), which puts the resting cheetah's feet MuJoCo's ~4 mm into the floor (README_planar.md)
  w.contact_soft = mujoco_soft(w.h, 0.5 * total);
  // a stop's effective inertia: the child's subtree about the anchor at qpos0 plus the armature
  for (int j = 1; j < m.body_count; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const BodySpec& sj = m.bodies[uj];
    double i_eff = sj.armature;
    for (int i = j; i < m.body_count; ++i) {
      int a = i;
      while (a > 0 && a != j) a = m.bodies[static_cast<std::size_t>(a)].parent;
      if (a != j) continue;  // not in j's subtree
      const auto u = static_cast<std::size_t>(i);
      const double dx = m.bodies[u].com_x - sj.origin_x, dy = m.bodies[u].com_z - sj.origin_z;
      i_eff += inertia[u] - (i > 0 ? m.bodies[u].armature : 0.0f) + mass[u] * (dx * dx + dy * dy);
    }
    const Soft stop = mujoco_soft(w.h, i_eff);
    dJointSetHingeParam(w.hinge[uj], dParamStopERP, stop.erp);
    dJointSetHingeParam(w.hinge[uj], dParamStopCFM, stop.cfm);
  }
}

void PlanarRobot::set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  ensure_ode_ready();
  World& w = *w_;
  const ModelSpec& m = w.model;
  // forward kinematics down the tree (parents come first): angle, origin, origin velocity
  std::array<double, kMaxBodies> omega{};
  std::array<std::array<double, 2>, kMaxBodies> origin{}, velocity{};
  auto rotate = [](double a, double x, double y) {
    return std::array<double, 2>{std::cos(a) * x - std::sin(a) * y,
                                 std::sin(a) * x + std::cos(a) * y};
  };
  w.theta[0] = -static_cast<double>(qpos[2]);
  omega[0] = -static_cast<double>(qvel[2]);
  origin[0] = {w.origin0[0][0] + qpos[0], static_cast<double>(qpos[1]) + m.root_z_ref};
  velocity[0] = {qvel[0], qvel[1]};
  for (int i = 1; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto p = static_cast<std::size_t>(m.bodies[u].parent);
    const auto d = static_cast<std::size_t>(i + 2);
    w.theta[u] = w.theta[p] + w.sigma[u] * qpos[d];
    omega[u] = omega[p] + w.sigma[u] * qvel[d];
    const auto r =
        rotate(w.theta[p], w.origin0[u][0] - w.origin0[p][0], w.origin0[u][1] - w.origin0[p][1]);
    origin[u] = {origin[p][0] + r[0], origin[p][1] + r[1]};
    velocity[u] = {velocity[p][0] - omega[p] * r[1], velocity[p][1] + omega[p] * r[0]};
  }
  for (int i = 0; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    dBodyID b = w.body[u];
    const auto c = rotate(w.theta[u], w.com_local[u][0], w.com_local[u][1]);
    dBodySetPosition(b, origin[u][0] + c[0], origin[u][1] + c[1], 0);
    const dQuaternion q = {std::cos(0.5 * w.theta[u]), 0, 0, std::sin(0.5 * w.theta[u])};
    dBodySetQuaternion(b, q);
    if (i == 0 && w.fixed_root) continue;  // welded: stays at rest
    dBodySetLinearVel(b, velocity[u][0] - omega[u] * c[1], velocity[u][1] + omega[u] * c[0], 0);
    dBodySetAngularVel(b, 0, 0, omega[u]);
  }
  w.contact_count = 0;
}

void PlanarRobot::get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
  const World& w = *w_;
  const ModelSpec& m = w.model;
  dBodyID torso = w.body[0];
  const dReal* p = dBodyGetPosition(torso);
  const dReal* v = dBodyGetLinearVel(torso);
  const double th = w.theta[0], om = dBodyGetAngularVel(torso)[2];
  // the frame origin is the COM minus the rotated COM offset; its velocity v + om x (-R c)
  const double cx = std::cos(th) * w.com_local[0][0] - std::sin(th) * w.com_local[0][1];
  const double cy = std::sin(th) * w.com_local[0][0] + std::cos(th) * w.com_local[0][1];
  qpos[0] = static_cast<float>(p[0] - cx - w.origin0[0][0]);
  qpos[1] = static_cast<float>(p[1] - cy - m.root_z_ref);
  qpos[2] = static_cast<float>(-th);
  qvel[0] = static_cast<float>(v[0] + om * cy);
  qvel[1] = static_cast<float>(v[1] - om * cx);
  qvel[2] = static_cast<float>(-om);
  for (int i = 1; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto pa = static_cast<std::size_t>(m.bodies[u].parent);
    qpos[u + 2] = static_cast<float>(w.sigma[u] * (w.theta[u] - w.theta[pa]));
    qvel[u + 2] = static_cast<float>(
        w.sigma[u] * (dBodyGetAngularVel(w.body[u])[2] - dBodyGetAngularVel(w.body[pa])[2]));
  }
}

void PlanarRobot::step(std::span<const float> ctrl) noexcept {
  ensure_ode_ready();
  World& w = *w_;
  for (int s = 0; s < w.substeps; ++s) {
    w.collide_all();
    w.apply_torques(ctrl);
    // dWorldStep: the direct (Dantzig LCP) solver, exact for each step's constraints with no
    // iteration count to tune; QuickStep's SOR needs 50-100 iterations at these mass and
    // inertia ratios (spec 7.4), and with at most ~120 rows the direct solve is cheap
    dWorldStep(w.world, w.h);
    dJointGroupEmpty(w.contact_group);
    w.project();
  }
}

float PlanarRobot::root_x() const noexcept {
  const World& w = *w_;
  const double th = w.theta[0];
  const double cx = std::cos(th) * w.com_local[0][0] - std::sin(th) * w.com_local[0][1];
  return static_cast<float>(dBodyGetPosition(w.body[0])[0] - cx - w.origin0[0][0]);
}

int PlanarRobot::touching_contacts() const noexcept {
  return w_->contact_count;
}
float PlanarRobot::contact_friction(int k) const noexcept {
  return w_->contact_mu[static_cast<std::size_t>(k)];
}

float PlanarRobot::max_joint_gap() const noexcept {
  double gap = 0.0;
  for (int j = 1; j < w_->model.body_count; ++j) {
    dVector3 a, b;
    dJointGetHingeAnchor(w_->hinge[static_cast<std::size_t>(j)], a);
    dJointGetHingeAnchor2(w_->hinge[static_cast<std::size_t>(j)], b);
    gap = std::max(gap, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
  }
  return static_cast<float>(gap);
}

}  // namespace csro::envs::ode
