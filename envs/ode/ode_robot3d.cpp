#include "envs/ode/ode_robot3d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <ode/ode.h>

#include "envs/ode/ode_init.hpp"

namespace csro::envs::ode {
namespace {

constexpr unsigned long kFloorBits = 0x1;
constexpr unsigned long kRobotBits = 0x2;
constexpr int kMaxContacts = 64;      // per sub-step; more than any pose of these robots makes
constexpr int kMaxPointsPerPair = 4;  // spec 7.4

// MuJoCo's default solref (tau 0.02 s, zeta 1) with impedance d ~ d_max = 0.95 (solimp 0.9 0.95),
// as a mass-normalised spring k and damper b (spec 4.4): k = d / (d_max^2 tau^2 zeta^2),
// b = 2 / (d_max tau). ODE's ERP/CFM for a spring-damper over a step h: ERP = h k / (h k + b),
// CFM = 1 / (m_eff (h k + b)) with m_eff the effective mass (inertia) of the constraint.
constexpr double kSolrefTau = 0.02, kImpedance = 0.95;
constexpr double kSoftK = kImpedance / (kImpedance * kImpedance * kSolrefTau * kSolrefTau);
constexpr double kSoftB = 2.0 / (kImpedance * kSolrefTau);
double soft_erp(double h) {
  return h * kSoftK / (h * kSoftK + kSoftB);
}
double soft_cfm(double h, double m_eff) {
  return 1.0 / (m_eff * (h * kSoftK + kSoftB));
}

Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Vec3 operator*(double s, Vec3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 normalized(Vec3 a) {
  return (1.0 / std::sqrt(dot(a, a))) * a;
}
Vec3 vec(const dReal* p) {
  return {p[0], p[1], p[2]};
}
// ODE's dMatrix3 is 3x4 row-major
Vec3 rot(const dReal* R, Vec3 v) {
  return {R[0] * v.x + R[1] * v.y + R[2] * v.z, R[4] * v.x + R[5] * v.y + R[6] * v.z,
          R[8] * v.x + R[9] * v.y + R[10] * v.z};
}
Vec3 rot_t(const dReal* R, Vec3 v) {
  return {R[0] * v.x + R[4] * v.y + R[8] * v.z, R[1] * v.x + R[5] * v.y + R[9] * v.z,
          R[2] * v.x + R[6] * v.y + R[10] * v.z};
}

// A geom's mass in world coordinates (reference point = world origin), MuJoCo's formulas.
void geom_mass(const GeomSpec3d& g, double density, dMass* m) {
  if (g.sphere) {
    dMassSetSphere(m, density, g.radius);
    dMassTranslate(m, g.a.x, g.a.y, g.a.z);
    return;
  }
  const Vec3 d = g.b - g.a;
  dMassSetCapsule(m, density, 3, g.radius, std::sqrt(dot(d, d)));
  dMatrix3 R;
  dRFromZAxis(R, d.x, d.y, d.z);
  dMassRotate(m, R);
  const Vec3 mid = 0.5 * (g.a + g.b);
  dMassTranslate(m, mid.x, mid.y, mid.z);
}

}  // namespace

struct Robot3d::World {
  RobotSpec3d spec;
  Robot3dOptions options;
  int substeps = 0;
  double h = 0.0;
  Armature armature = Armature::lumped;

  WorldThreading threading;  // destroyed after the world (see ode_init.hpp)
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;
  dGeomID floor = nullptr;
  std::array<dBodyID, kMaxOdeBodies3d> body{};
  std::array<dJointID, kMaxHinges3d> hinge{};
  std::array<dJointID, kMaxHinges3d> rate_row{};  // Armature::joint: armature + damping rows
  std::array<dGeomID, kMaxGeoms3d> geom{};
  std::array<int, kMaxOdeBodies3d> parent{};  // -1 for the root
  std::array<Vec3, kMaxOdeBodies3d> com0{};   // ODE body positions at qpos0
  // MuJoCo bodies: mass, COM at qpos0 and inertia about it (world axes at qpos0, row-major 3x3)
  std::array<double, kMaxMjBodies3d> mj_mass{};
  std::array<Vec3, kMaxMjBodies3d> mj_com0{};
  std::array<std::array<double, 9>, kMaxMjBodies3d> mj_inertia0{};
  // ode bodies a, b may not collide (same rigid body or MuJoCo parent-child through dummies)
  std::array<std::array<bool, kMaxOdeBodies3d>, kMaxOdeBodies3d> excluded{};

  double contact_erp = 0.0, contact_cfm = 0.0;
  std::array<dContact, kMaxContacts> contacts{};
  int contact_count = 0;

  ~World() {
    if (contact_group) dJointGroupDestroy(contact_group);
    if (space) dSpaceDestroy(space);  // destroys its geoms (cleanup mode on)
    if (world) dWorldDestroy(world);  // destroys bodies and joints
  }

  void build();
  void apply_torques(std::span<const float> ctrl) noexcept;
  static void near_callback(void* data, dGeomID a, dGeomID b);
};

void Robot3d::World::build() {
  const RobotSpec3d& s = spec;
  const int nb = s.ode_body_count, nm = static_cast<int>(s.mj_to_ode.size());
  const int nh = static_cast<int>(s.hinges.size()), ng = static_cast<int>(s.geoms.size());
  if (nb < 1 || nb > kMaxOdeBodies3d || nm < 1 || nm > kMaxMjBodies3d || nh > kMaxHinges3d ||
      ng > kMaxGeoms3d)
    throw std::invalid_argument("ode robot: model too large for the fixed tables (bodies " +
                                std::to_string(nb) + ", hinges " + std::to_string(nh) + ", geoms " +
                                std::to_string(ng) + ")");

  world = dWorldCreate();
  threading.attach(world);
  dWorldSetGravity(world, 0.0, 0.0, -9.81);
  // joint rows (hinges) stiff; stops and contacts get their own soft ERP/CFM below
  dWorldSetERP(world, 0.2);
  dWorldSetCFM(world, 1e-6);
  dWorldSetQuickStepNumIterations(world, options.quick_iterations);
  dWorldSetAutoDisableFlag(world, 0);
  dWorldSetContactSurfaceLayer(world, 0.0);
  // reserve the step arena up front (robots this size need a few 10 kB), so dWorldStep does not
  // grow it mid-episode
  dWorldStepReserveInfo reserve{};
  reserve.struct_size = sizeof reserve;
  reserve.reserve_factor = 2.0f;
  reserve.reserve_minimum = 1u << 20;
  dWorldSetStepMemoryReservationPolicy(world, &reserve);
  space = dSimpleSpaceCreate(nullptr);
  dSpaceSetCleanup(space, 1);
  contact_group = dJointGroupCreate(0);
  floor = dCreatePlane(space, 0.0, 0.0, 1.0, 0.0);
  dGeomSetCategoryBits(floor, kFloorBits);
  dGeomSetCollideBits(floor, options.contacts ? kRobotBits : 0);

  // MuJoCo bodies' mass from their geoms
  std::array<dMass, kMaxMjBodies3d> mj{};
  for (int i = 0; i < nm; ++i) dMassSetZero(&mj[static_cast<std::size_t>(i)]);
  for (const GeomSpec3d& g : s.geoms) {
    dMass m;
    geom_mass(g, s.density, &m);
    dMassAdd(&mj[static_cast<std::size_t>(g.mj_body)], &m);
  }
  for (int i = 0; i < nm; ++i) {
    const auto u = static_cast<std::size_t>(i);
    mj_mass[u] = mj[u].mass;
    mj_com0[u] = vec(mj[u].c);
    dMass about_com = mj[u];
    dMassTranslate(&about_com, -about_com.c[0], -about_com.c[1], -about_com.c[2]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        mj_inertia0[u][static_cast<std::size_t>(3 * r + c)] = about_com.I[4 * r + c];
  }

  // Armature::joint: a hinge with armature or damping gets its rate row (below) instead
  auto use_row = [&](const HingeSpec3d& hs) {
    return armature == Armature::joint && (hs.armature > 0.0 || hs.damping > 0.0);
  };
  // ODE bodies: their MuJoCo bodies, or a dummy at the anchor of the hinge that moves them
  std::array<dMass, kMaxOdeBodies3d> om{};
  std::array<int, kMaxOdeBodies3d> mover{};  // the hinge moving each body
  mover.fill(-1);
  parent.fill(-1);
  for (int i = 0; i < nb; ++i) dMassSetZero(&om[static_cast<std::size_t>(i)]);
  for (int i = 0; i < nm; ++i)
    dMassAdd(&om[static_cast<std::size_t>(s.mj_to_ode[static_cast<std::size_t>(i)])],
             &mj[static_cast<std::size_t>(i)]);
  for (int j = 0; j < nh; ++j) {
    const HingeSpec3d& hs = s.hinges[static_cast<std::size_t>(j)];
    const auto c = static_cast<std::size_t>(hs.child);
    if (hs.child <= 0 || hs.child >= nb || hs.parent < 0 || hs.parent >= hs.child || mover[c] >= 0)
      throw std::invalid_argument("ode robot: hinge " + std::to_string(j) +
                                  " must move a later body than its parent, once");
    mover[c] = j;
    parent[c] = hs.parent;
    if (om[c].mass <= 0.0) {
      // a dummy: a small sphere whose inertia is dummy_inertia, at the anchor
      dMassSetSphereTotal(&om[c], s.dummy_mass, std::sqrt(2.5 * s.dummy_inertia / s.dummy_mass));
      dMassTranslate(&om[c], hs.anchor.x, hs.anchor.y, hs.anchor.z);
    }
  }
  for (int i = 0; i < nb; ++i) {
    const auto u = static_cast<std::size_t>(i);
    dMass& m = om[u];
    com0[u] = vec(m.c);
    dMassTranslate(&m, -m.c[0], -m.c[1], -m.c[2]);
    m.c[0] = m.c[1] = m.c[2] = 0.0;
    if (mover[u] >= 0 && !use_row(s.hinges[static_cast<std::size_t>(mover[u])])) {
      // armature lumped into the child (spec 7.3 option B): I += a n n^T
      const HingeSpec3d& hs = s.hinges[static_cast<std::size_t>(mover[u])];
      const Vec3 n = normalized(hs.axis);
      const double nv[3] = {n.x, n.y, n.z};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.I[4 * r + c] += hs.armature * nv[r] * nv[c];
    }
    body[u] = dBodyCreate(world);
    dBodySetPosition(body[u], com0[u].x, com0[u].y, com0[u].z);
    dBodySetMass(body[u], &m);
    dBodySetData(body[u], reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    dBodySetGyroscopicMode(body[u], 1);
  }
  if (options.fixed_root) dBodySetKinematic(body[0]);

  // geoms: collision radius inflated by the margin, offset from the body's COM, unrotated bodies
  for (int g = 0; g < ng; ++g) {
    const GeomSpec3d& gs = s.geoms[static_cast<std::size_t>(g)];
    const int ob = s.mj_to_ode[static_cast<std::size_t>(gs.mj_body)];
    dGeomID id;
    Vec3 centre = gs.a;
    dMatrix3 R;
    dRSetIdentity(R);
    if (gs.sphere) {
      id = dCreateSphere(space, gs.radius + s.margin);
    } else {
      const Vec3 d = gs.b - gs.a;
      id = dCreateCapsule(space, gs.radius + s.margin, std::sqrt(dot(d, d)));
      dRFromZAxis(R, d.x, d.y, d.z);
      centre = 0.5 * (gs.a + gs.b);
    }
    dGeomSetBody(id, body[static_cast<std::size_t>(ob)]);
    const Vec3 off = centre - com0[static_cast<std::size_t>(ob)];
    dGeomSetOffsetPosition(id, off.x, off.y, off.z);
    dGeomSetOffsetRotation(id, R);
    dGeomSetCategoryBits(id, kRobotBits);
    dGeomSetCollideBits(id, !options.contacts  ? 0
                            : s.self_collision ? (kFloorBits | kRobotBits)
                                               : kFloorBits);
    geom[static_cast<std::size_t>(g)] = id;
  }

  // collision filter: MuJoCo skips a body and its parent; through dummies the "parent" of a real
  // body is its nearest real ancestor
  auto is_dummy = [&](int b) {
    for (int i = 0; i < nm; ++i)
      if (s.mj_to_ode[static_cast<std::size_t>(i)] == b) return false;
    return true;
  };
  for (int b = 0; b < nb; ++b) {
    excluded[static_cast<std::size_t>(b)][static_cast<std::size_t>(b)] = true;
    int p = parent[static_cast<std::size_t>(b)];
    while (p >= 0 && is_dummy(p)) p = parent[static_cast<std::size_t>(p)];
    if (p >= 0)
      excluded[static_cast<std::size_t>(b)][static_cast<std::size_t>(p)] =
          excluded[static_cast<std::size_t>(p)][static_cast<std::size_t>(b)] = true;
  }

  // hinges, and their soft stops: effective inertia = the child's subtree about the hinge axis
  const double erp = soft_erp(h);
  for (int j = 0; j < nh; ++j) {
    const HingeSpec3d& hs = s.hinges[static_cast<std::size_t>(j)];
    const Vec3 n = normalized(hs.axis);
    double inertia = 0.0;
    for (int b = hs.child; b < nb; ++b) {
      int a = b;
      while (a > hs.child) a = parent[static_cast<std::size_t>(a)];
      if (a != hs.child) continue;
      dMass m;
      dBodyGetMass(body[static_cast<std::size_t>(b)], &m);
      const Vec3 In = {m.I[0] * n.x + m.I[1] * n.y + m.I[2] * n.z,
                       m.I[4] * n.x + m.I[5] * n.y + m.I[6] * n.z,
                       m.I[8] * n.x + m.I[9] * n.y + m.I[10] * n.z};
      const Vec3 r = com0[static_cast<std::size_t>(b)] - hs.anchor;
      const Vec3 perp = r - dot(r, n) * n;
      inertia += dot(n, In) + m.mass * dot(perp, perp);
    }
    if (use_row(hs)) inertia += hs.armature;  // else already in the child's I
    dJointID id = dJointCreateHinge(world, nullptr);
    dJointAttach(id, body[static_cast<std::size_t>(hs.child)],
                 body[static_cast<std::size_t>(hs.parent)]);
    dJointSetHingeAnchor(id, hs.anchor.x, hs.anchor.y, hs.anchor.z);
    dJointSetHingeAxis(id, n.x, n.y, n.z);
    dJointSetHingeParam(id, dParamLoStop, hs.lo);
    dJointSetHingeParam(id, dParamHiStop, hs.hi);
    dJointSetHingeParam(id, dParamStopERP, erp);
    dJointSetHingeParam(id, dParamStopCFM, soft_cfm(h, inertia));
    dJointSetHingeParam(id, dParamBounce, 0.0);
    hinge[static_cast<std::size_t>(j)] = id;
    if (use_row(hs)) {
      // one row, J qdot = the hinge's rate (child = body1, the axis fixed in the child)
      dJointID row = dJointCreateAMotor(world, nullptr);
      dJointAttach(row, body[static_cast<std::size_t>(hs.child)],
                   body[static_cast<std::size_t>(hs.parent)]);
      dJointSetAMotorMode(row, dAMotorUser);
      dJointSetAMotorNumAxes(row, 1);
      dJointSetAMotorAxis(row, 0, 1, n.x, n.y, n.z);
      dJointSetAMotorParam(row, dParamFMax, dInfinity);
      // ODE's soft row: force = (vel - qdot') / CFM. With CFM = 1 / (a/h + d) and
      // vel = a qdot / (a + d h) that is -a (qdot' - qdot) / h - d qdot'.
      dJointSetAMotorParam(row, dParamCFM, 1.0 / (hs.armature / h + hs.damping));
      rate_row[static_cast<std::size_t>(j)] = row;
    }
  }

  contact_erp = erp;
  contact_cfm = soft_cfm(h, s.contact_mass);
}

void Robot3d::World::apply_torques(std::span<const float> ctrl) noexcept {
  for (std::size_t j = 0; j < spec.hinges.size(); ++j) {
    const HingeSpec3d& hs = spec.hinges[j];
    const dReal q = dJointGetHingeAngle(hinge[j]), qd = dJointGetHingeAngleRate(hinge[j]);
    const double u = ctrl[static_cast<std::size_t>(hs.actuator)];
    if (rate_row[j] != nullptr) {
      dJointSetAMotorParam(rate_row[j], dParamVel,
                           hs.armature * qd / (hs.armature + hs.damping * h));
      dJointAddHingeTorque(hinge[j], hs.gear * u - hs.stiffness * q);
    } else {
      dJointAddHingeTorque(hinge[j], hs.gear * u - hs.stiffness * q - hs.damping * qd);
    }
  }
}

// Fills the fixed contact buffer; filtering by category bits happened in the space already.
void Robot3d::World::near_callback(void* data, dGeomID a, dGeomID b) {
  World& w = *static_cast<World*>(data);
  const dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  const bool floor_pair = ba == nullptr || bb == nullptr;
  if (!floor_pair) {
    const auto ia = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(dBodyGetData(ba)));
    const auto ib = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(dBodyGetData(bb)));
    if (w.excluded[ia][ib]) return;
  }
  const int room = std::min(kMaxContacts - w.contact_count, kMaxPointsPerPair);
  if (room <= 0) return;
  dContact* first = &w.contacts[static_cast<std::size_t>(w.contact_count)];
  const int n = dCollide(a, b, room, &first->geom, sizeof(dContact));
  for (int k = 0; k < n; ++k) {
    dContact& c = first[k];
    c.surface = dSurfaceParameters{};
    c.surface.mode = dContactSoftERP | dContactSoftCFM | (floor_pair ? dContactApprox1 : 0);
    // floor: MuJoCo's max rule (robot and floor share mu here); robot-robot: condim 1, no friction
    c.surface.mu = floor_pair ? w.spec.floor_friction : 0.0;
    c.surface.soft_erp = w.contact_erp;
    c.surface.soft_cfm = w.contact_cfm;
    dJointID j = dJointCreateContact(w.world, w.contact_group, &c);
    dJointAttach(j, ba, bb);
  }
  w.contact_count += n;
}

Robot3d::Robot3d(const RobotSpec3d& spec, const Robot3dOptions& options)
    : w_(std::make_unique<World>()) {
  ensure_ode_ready();
  World& w = *w_;
  w.spec = spec;
  w.options = options;
  w.substeps = options.substeps > 0 ? options.substeps : spec.substeps;
  w.h = spec.substep * spec.substeps / w.substeps;
  w.armature = options.armature.value_or(spec.armature);
  w.build();
  // one warm step from qpos0 with the legs swinging sizes ODE's step arena and the contact
  // group's obstack to this robot; the env then puts the robot where it wants
  std::vector<float> qpos(static_cast<std::size_t>(qpos_dim()), 0.0f),
      qvel(static_cast<std::size_t>(qvel_dim()), 0.0f);
  std::vector<float> ctrl(static_cast<std::size_t>(spec.actuator_count), 1.0f);
  qpos[0] = static_cast<float>(spec.root_origin.x);
  qpos[1] = static_cast<float>(spec.root_origin.y);
  qpos[2] = static_cast<float>(spec.root_origin.z);
  qpos[3] = 1.0f;
  set_state(qpos, qvel);
  for (int t = 0; t < 20; ++t) step(ctrl);
  // then the worst case: a full contact buffer (kMaxContacts points on the root) solved once, so
  // the contact group's obstack and the step arena (reserve factor 2) hold any later sub-step
  set_state(qpos, qvel);
  for (int k = 0; k < kMaxContacts; ++k) {
    dContact c{};
    c.geom.pos[0] = w.com0[0].x + 0.01 * k;
    c.geom.pos[1] = w.com0[0].y;
    c.geom.pos[2] = w.com0[0].z;
    c.geom.normal[2] = 1.0;
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = 1.0;
    c.surface.soft_erp = w.contact_erp;
    c.surface.soft_cfm = w.contact_cfm;
    dJointAttach(dJointCreateContact(w.world, w.contact_group, &c), w.body[0], nullptr);
  }
  dWorldStep(w.world, w.h);
  dJointGroupEmpty(w.contact_group);
  set_state(qpos, qvel);
}

Robot3d::~Robot3d() = default;
Robot3d::Robot3d(Robot3d&&) noexcept = default;
Robot3d& Robot3d::operator=(Robot3d&&) noexcept = default;

const RobotSpec3d& Robot3d::spec() const noexcept {
  return w_->spec;
}
int Robot3d::qpos_dim() const noexcept {
  return 7 + static_cast<int>(w_->spec.hinges.size());
}
int Robot3d::qvel_dim() const noexcept {
  return 6 + static_cast<int>(w_->spec.hinges.size());
}
int Robot3d::mj_body_count() const noexcept {
  return static_cast<int>(w_->spec.mj_to_ode.size());
}
int Robot3d::contact_count() const noexcept {
  return w_->contact_count;
}
double Robot3d::substep_seconds() const noexcept {
  return w_->h;
}
int Robot3d::substeps() const noexcept {
  return w_->substeps;
}

void Robot3d::set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  ensure_ode_ready();
  World& w = *w_;
  const RobotSpec3d& s = w.spec;
  std::array<dQuaternion, kMaxOdeBodies3d> quat{};
  std::array<Vec3, kMaxOdeBodies3d> x{}, v{}, omega{};
  // the root: MuJoCo origin and quaternion, origin velocity and body-frame angular velocity
  dQuaternion& q0 = quat[0];
  q0[0] = qpos[3], q0[1] = qpos[4], q0[2] = qpos[5], q0[3] = qpos[6];
  const double norm = std::sqrt(q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
  if (norm > 1e-12) {
    for (int k = 0; k < 4; ++k) q0[k] /= norm;
  } else {
    q0[0] = 1.0, q0[1] = q0[2] = q0[3] = 0.0;
  }
  dMatrix3 R;
  dRfromQ(R, q0);
  const Vec3 origin{qpos[0], qpos[1], qpos[2]};
  x[0] = origin + rot(R, w.com0[0] - s.root_origin);
  omega[0] = rot(R, Vec3{qvel[3], qvel[4], qvel[5]});
  v[0] = Vec3{qvel[0], qvel[1], qvel[2]} + cross(omega[0], x[0] - origin);
  // the hinges, parents first: child = parent pose o anchor o R(axis, q)
  for (std::size_t j = 0; j < s.hinges.size(); ++j) {
    const HingeSpec3d& hs = s.hinges[j];
    const auto c = static_cast<std::size_t>(hs.child), p = static_cast<std::size_t>(hs.parent);
    const Vec3 n0 = normalized(hs.axis);
    dMatrix3 Rp;
    dRfromQ(Rp, quat[p]);
    const Vec3 anchor = x[p] + rot(Rp, hs.anchor - w.com0[p]);
    const Vec3 n = rot(Rp, n0);
    dQuaternion rel;
    dQFromAxisAndAngle(rel, n0.x, n0.y, n0.z, qpos[7 + j]);
    dQMultiply0(quat[c], quat[p], rel);
    dMatrix3 Rc;
    dRfromQ(Rc, quat[c]);
    x[c] = anchor + rot(Rc, w.com0[c] - hs.anchor);
    omega[c] = omega[p] + static_cast<double>(qvel[6 + j]) * n;
    v[c] = v[p] + cross(omega[p], anchor - x[p]) + cross(omega[c], x[c] - anchor);
  }
  for (int i = 0; i < s.ode_body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    dBodyID b = w.body[u];
    dBodySetPosition(b, x[u].x, x[u].y, x[u].z);
    dBodySetQuaternion(b, quat[u]);
    dBodySetLinearVel(b, v[u].x, v[u].y, v[u].z);
    dBodySetAngularVel(b, omega[u].x, omega[u].y, omega[u].z);
    dBodySetForce(b, 0.0, 0.0, 0.0);
    dBodySetTorque(b, 0.0, 0.0, 0.0);
  }
  w.contact_count = 0;
}

void Robot3d::get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
  const World& w = *w_;
  const dBodyID root = w.body[0];
  const dReal* R = dBodyGetRotation(root);
  const dReal* q = dBodyGetQuaternion(root);
  const Vec3 origin = vec(dBodyGetPosition(root)) + rot(R, w.spec.root_origin - w.com0[0]);
  dVector3 vo;
  dBodyGetPointVel(root, origin.x, origin.y, origin.z, vo);
  const Vec3 wb = rot_t(R, vec(dBodyGetAngularVel(root)));
  qpos[0] = static_cast<float>(origin.x);
  qpos[1] = static_cast<float>(origin.y);
  qpos[2] = static_cast<float>(origin.z);
  for (int k = 0; k < 4; ++k) qpos[static_cast<std::size_t>(3 + k)] = static_cast<float>(q[k]);
  qvel[0] = static_cast<float>(vo[0]);
  qvel[1] = static_cast<float>(vo[1]);
  qvel[2] = static_cast<float>(vo[2]);
  qvel[3] = static_cast<float>(wb.x);
  qvel[4] = static_cast<float>(wb.y);
  qvel[5] = static_cast<float>(wb.z);
  for (std::size_t j = 0; j < w.spec.hinges.size(); ++j) {
    qpos[7 + j] = static_cast<float>(dJointGetHingeAngle(w.hinge[j]));
    qvel[6 + j] = static_cast<float>(dJointGetHingeAngleRate(w.hinge[j]));
  }
}

Vec3 Robot3d::root_origin() const noexcept {
  const World& w = *w_;
  const dBodyID root = w.body[0];
  return vec(dBodyGetPosition(root)) + rot(dBodyGetRotation(root), w.spec.root_origin - w.com0[0]);
}

void Robot3d::step(std::span<const float> ctrl) noexcept {
  ensure_ode_ready();
  World& w = *w_;
  for (int s = 0; s < w.substeps; ++s) {
    w.apply_torques(ctrl);
    w.contact_count = 0;
    if (w.options.contacts) dSpaceCollide(w.space, &w, &World::near_callback);
    if (w.options.solver == Solver::direct)
      dWorldStep(w.world, w.h);
    else
      dWorldQuickStep(w.world, w.h);
    dJointGroupEmpty(w.contact_group);
  }
}

double Robot3d::mj_mass(int i) const noexcept {
  return w_->mj_mass[static_cast<std::size_t>(i)];
}

void Robot3d::mj_body_kinematics(int i, double com[3], double inertia[6], double omega[3],
                                 double vcom[3]) const noexcept {
  const World& w = *w_;
  const auto u = static_cast<std::size_t>(i);
  const auto ob = static_cast<std::size_t>(w.spec.mj_to_ode[u]);
  const dBodyID b = w.body[ob];
  const dReal* R = dBodyGetRotation(b);
  const Vec3 x = vec(dBodyGetPosition(b));
  const Vec3 c = x + rot(R, w.mj_com0[u] - w.com0[ob]);
  const Vec3 om = vec(dBodyGetAngularVel(b));
  const Vec3 vc = vec(dBodyGetLinearVel(b)) + cross(om, c - x);
  // I_world = R I0 R^T
  const std::array<double, 9>& I0 = w.mj_inertia0[u];
  double RI[9], Iw[9];
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      RI[3 * r + k] = R[4 * r + 0] * I0[static_cast<std::size_t>(k)] +
                      R[4 * r + 1] * I0[static_cast<std::size_t>(3 + k)] +
                      R[4 * r + 2] * I0[static_cast<std::size_t>(6 + k)];
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      Iw[3 * r + k] = RI[3 * r + 0] * R[4 * k + 0] + RI[3 * r + 1] * R[4 * k + 1] +
                      RI[3 * r + 2] * R[4 * k + 2];
  com[0] = c.x, com[1] = c.y, com[2] = c.z;
  inertia[0] = Iw[0], inertia[1] = Iw[4], inertia[2] = Iw[8];
  inertia[3] = Iw[1], inertia[4] = Iw[2], inertia[5] = Iw[5];
  omega[0] = om.x, omega[1] = om.y, omega[2] = om.z;
  vcom[0] = vc.x, vcom[1] = vc.y, vcom[2] = vc.z;
}

void Robot3d::mass_center(double out[3]) const noexcept {
  const World& w = *w_;
  double m = 0.0, acc[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < w.spec.mj_to_ode.size(); ++i) {
    const auto ob = static_cast<std::size_t>(w.spec.mj_to_ode[i]);
    const dBodyID b = w.body[ob];
    const Vec3 c = vec(dBodyGetPosition(b)) + rot(dBodyGetRotation(b), w.mj_com0[i] - w.com0[ob]);
    acc[0] += w.mj_mass[i] * c.x;
    acc[1] += w.mj_mass[i] * c.y;
    acc[2] += w.mj_mass[i] * c.z;
    m += w.mj_mass[i];
  }
  for (int k = 0; k < 3; ++k) out[k] = acc[k] / m;
}

}  // namespace csro::envs::ode
