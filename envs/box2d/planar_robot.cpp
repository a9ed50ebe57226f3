#include "envs/box2d/planar_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <box2d/box2d.h>

namespace csro::envs::box2d {
namespace {

constexpr std::uint16_t kFloorBits = 0x0001;
constexpr std::uint16_t kRobotBits = 0x0002;
constexpr int kMaxFixtures = 2;  // one per capsule
// half-width of a capsule's polygon core: the rounded box differs from the capsule by at most this
constexpr float kCoreHalfWidth = 0.0005f;

// MuJoCo's friction rule: mu = max of the two geoms (Box2D would mix sqrt(mu_a mu_b)); contacts
// between two robot bodies (the hopper's condim-1 geoms) have none.
class FrictionRule final : public b2ContactListener {
 public:
  void PreSolve(b2Contact* contact, const b2Manifold*) override {
    const b2Fixture* a = contact->GetFixtureA();
    const b2Fixture* b = contact->GetFixtureB();
    const bool floor =
        ((a->GetFilterData().categoryBits | b->GetFilterData().categoryBits) & kFloorBits) != 0;
    contact->SetFriction(floor ? std::max(a->GetFriction(), b->GetFriction()) : 0.0f);
  }
};

b2Vec2 cross(float w, b2Vec2 r) {
  return {-w * r.y, w * r.x};
}
b2Vec2 rotate(float angle, b2Vec2 r) {
  const float c = std::cos(angle), s = std::sin(angle);
  return {c * r.x - s * r.y, s * r.x + c * r.y};
}

}  // namespace

struct PlanarRobot::World {
  ModelSpec model;
  int substeps, velocity_iterations, position_iterations;
  float h;           // sub-step, s
  bool cold = true;  // the next sub-step starts without warm-start impulses

  b2World world{b2Vec2(0.0f, -9.81f)};
  FrictionRule friction_rule;
  b2Body* ground = nullptr;
  b2Fixture* floor = nullptr;
  std::array<b2Body*, kMaxBodies> body{};
  std::array<std::array<b2Fixture*, kMaxFixtures>, kMaxBodies> fixtures{};
  std::array<int, kMaxBodies> fixture_count{};
  std::array<b2RevoluteJoint*, kMaxJoints> joint{};
  std::array<b2Body*, kMaxBodies> rotor{};          // body i's armature flywheel (Armature::rotor)
  std::array<float, kMaxBodies> lumped_armature{};  // armature added to body i's inertia

  // body i's hinge (i >= 1): sign, parent, and the torque law's current coefficients
  std::array<float, kMaxBodies> sigma{};
  std::array<float, kMaxBodies> stiffness{}, damping{}, gear{};
  // Box2D-frame geometry at qpos0: body origins (world) and COMs (body-local)
  std::array<b2Vec2, kMaxBodies> origin0{}, com_local{};

  void build(const RobotOptions& opt);
  void warm_up();
  void apply_torques(std::span<const float> ctrl);
};

void PlanarRobot::World::build(const RobotOptions& opt) {
  world.SetAllowSleeping(false);
  world.SetContinuousPhysics(false);  // no TOI sub-stepping: the sub-steps are short already
  world.SetContactListener(&friction_rule);

  // the floor: a two-sided edge whose skin (b2_polygonRadius) tops out at y = 0
  b2BodyDef gd;
  ground = world.CreateBody(&gd);
  b2EdgeShape edge;
  edge.SetTwoSided(b2Vec2(-1000.0f, -b2_polygonRadius), b2Vec2(1000.0f, -b2_polygonRadius));
  b2FixtureDef gfd;
  gfd.shape = &edge;
  gfd.friction = model.floor_friction;
  gfd.filter.categoryBits = kFloorBits;
  gfd.filter.maskBits = kRobotBits;
  floor = ground->CreateFixture(&gfd);

  const std::uint16_t mask = !opt.contacts          ? 0
                             : model.self_collision ? (kFloorBits | kRobotBits)
                                                    : kFloorBits;
  bool pinned_ground = false;  // a flywheel pin holds the ground in the island (below)
  for (int i = 0; i < model.body_count; ++i) {
    const BodySpec& s = model.bodies[static_cast<std::size_t>(i)];
    const auto u = static_cast<std::size_t>(i);
    origin0[u] = b2Vec2(s.origin_x, s.origin_z);
    com_local[u] = b2Vec2(s.com_x - s.origin_x, s.com_z - s.origin_z);

    b2BodyDef bd;
    bd.type = (i == 0 && opt.fixed_root) ? b2_staticBody : b2_dynamicBody;
    bd.position = origin0[u];
    bd.angle = 0.0f;
    bd.allowSleep = false;
    body[u] = world.CreateBody(&bd);

    // a capsule is one rounded box: a core of half-width kCoreHalfWidth along the segment and a
    // polygon radius making up the rest (Box2D's polygon collision honours m_radius), so each
    // capsule is one fixture; density 0, the mass is set below
    b2FixtureDef fd;
    fd.density = 0.0f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = kRobotBits;
    fd.filter.maskBits = mask;
    for (int c = 0; c < s.capsule_count; ++c) {
      const CapsuleSpec& cap = s.capsules[static_cast<std::size_t>(c)];
      const b2Vec2 a(cap.x0 - s.origin_x, cap.z0 - s.origin_z),
          b(cap.x1 - s.origin_x, cap.z1 - s.origin_z);
      const b2Vec2 d = b - a;
      b2PolygonShape box;
      box.SetAsBox(0.5f * d.Length(), kCoreHalfWidth, 0.5f * (a + b), std::atan2(d.y, d.x));
      box.m_radius = cap.radius - kCoreHalfWidth;
      fd.shape = &box;
      fd.friction = cap.friction;
      fixtures[u][static_cast<std::size_t>(fixture_count[u]++)] = body[u]->CreateFixture(&fd);
    }

    if (i == 0) continue;
    // the hinge at the child's origin; engine relative angle = sigma * q (spec 7.1)
    const float sg = -s.axis_y;
    sigma[u] = sg;
    stiffness[u] = s.stiffness;
    lumped_armature[u] = s.armature;
    damping[u] = s.damping;
    gear[u] = s.gear;
    b2RevoluteJointDef jd;
    jd.Initialize(body[static_cast<std::size_t>(s.parent)], body[u], origin0[u]);
    jd.collideConnected = false;
    jd.enableLimit = true;
    jd.lowerAngle = sg > 0 ? s.range_lo : -s.range_hi;
    jd.upperAngle = sg > 0 ? s.range_hi : -s.range_lo;
    jd.enableMotor = false;
    joint[u - 1] = static_cast<b2RevoluteJoint*>(world.CreateJoint(&jd));

    if (opt.armature != Armature::rotor || s.armature <= 0.0f) continue;
    // the armature flywheel: pinned to the world away from the robot (it has no fixtures),
    // no gravity, inertia a, and geared so that its angle = the hinge's relative angle
    // (gear: coordinate1 + ratio * coordinate2 = const, ratio -1)
    b2BodyDef rd;
    rd.type = b2_dynamicBody;
    rd.position = b2Vec2(0.0f, -10.0f - static_cast<float>(i));
    rd.gravityScale = 0.0f;
    rd.allowSleep = false;
    rotor[u] = world.CreateBody(&rd);
    b2MassData md;
    md.mass = 1.0f;
    md.center = b2Vec2(0.0f, 0.0f);
    md.I = s.armature;
    rotor[u]->SetMassData(&md);
    b2RevoluteJointDef pin;
    pin.Initialize(ground, rotor[u], rd.position);
    b2GearJointDef gear_def;
    gear_def.bodyA = body[u];
    gear_def.bodyB = rotor[u];
    gear_def.joint1 = joint[u - 1];
    gear_def.joint2 = world.CreateJoint(&pin);
    gear_def.ratio = -1.0f;
    world.CreateJoint(&gear_def);
    lumped_armature[u] = 0.0f;
    // The gear copies what it needs from its joints when it is made, and a pin never pushes:
    // its flywheel has no gravity and gets only angular impulses, so it rests exactly on the
    // pin point and every pin impulse is 0. The pin's one duty left is to put the ground into
    // the island, where the gear reads it as its fourth body. The free robot is one island, so
    // the first pin does that for all and the others go (each cost as much as a hinge in every
    // solver iteration); a welded torso splits it into one island per limb (islands do not
    // cross a static body), so there every pin stays.
    if (pinned_ground && !opt.fixed_root) world.DestroyJoint(gear_def.joint2);
    pinned_ground = true;
  }
}

// Box2D grows its pools (contact blocks, the broad-phase pair and move buffers, tree nodes) the
// first time they are needed. Pile every body onto the floor with the centre of its capsules at
// the origin, so every fixture pair overlaps at once (the most pairs the broad phase can report)
// and every contact kind is made, and step; the constructor then swings the joints against their
// limits for a while. Later steps and resets stay within these high-water marks.
void PlanarRobot::World::warm_up() {
  for (int i = 0; i < model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const BodySpec& s = model.bodies[u];
    b2Vec2 centre(0.0f, 0.0f);
    for (int c = 0; c < s.capsule_count; ++c) {
      const CapsuleSpec& cap = s.capsules[static_cast<std::size_t>(c)];
      centre +=
          b2Vec2(0.5f * (cap.x0 + cap.x1) - s.origin_x, 0.5f * (cap.z0 + cap.z1) - s.origin_z);
    }
    body[u]->SetTransform(-(1.0f / static_cast<float>(s.capsule_count)) * centre, 0.0f);
  }
  world.Step(h, velocity_iterations, position_iterations);
}

void PlanarRobot::World::apply_torques(std::span<const float> ctrl) {
  for (int i = 1; i < model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    b2Body* child = body[u];
    b2Body* parent = body[static_cast<std::size_t>(model.bodies[u].parent)];
    const float sg = sigma[u];
    const float q = sg * (child->GetAngle() - parent->GetAngle());
    const float qd = sg * (child->GetAngularVelocity() - parent->GetAngularVelocity());
    const float tau = gear[u] * ctrl[u - 1] - stiffness[u] * q - damping[u] * qd;
    child->ApplyTorque(sg * tau, true);
    parent->ApplyTorque(-sg * tau, true);  // a no-op on a static (welded) torso
  }
}

PlanarRobot::PlanarRobot(const ModelSpec& model, const RobotOptions& options)
    : w_(std::make_unique<World>()) {
  World& w = *w_;
  w.model = model;
  w.substeps = options.substeps > 0 ? options.substeps : model.substeps;
  w.velocity_iterations =
      options.velocity_iterations > 0 ? options.velocity_iterations : model.velocity_iterations;
  w.position_iterations =
      options.position_iterations > 0 ? options.position_iterations : model.position_iterations;
  w.h = static_cast<float>(model.control_dt() / w.substeps);
  w.build(options);
  set_scale(PhysicsScale::nominal());
  w.warm_up();

  // then swing every joint between its limits from qpos0 (contacts, limits, island sizes)
  std::array<float, kMaxDofs> qpos{}, qvel{};
  std::array<float, kMaxJoints> ctrl{};
  qpos[1] = model.bodies[0].origin_z - model.root_z_ref;
  const std::span<const float> q0(qpos.data(), static_cast<std::size_t>(dof_count()));
  const std::span<const float> v0(qvel.data(), static_cast<std::size_t>(dof_count()));
  set_state(q0, v0);
  for (int t = 0; t < 40; ++t) {
    ctrl.fill((t / 5) % 2 == 0 ? 1.0f : -1.0f);
    step(ctrl);
  }
  set_state(q0, v0);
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
b2World& PlanarRobot::world() noexcept {
  return w_->world;
}
const b2Body* PlanarRobot::body(int i) const noexcept {
  return w_->body[static_cast<std::size_t>(i)];
}

void PlanarRobot::set_scale(const PhysicsScale& scale) noexcept {
  World& w = *w_;
  w.floor->SetFriction(w.model.floor_friction * scale.friction[0]);
  for (int i = 0; i < w.model.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const BodySpec& s = w.model.bodies[u];
    // Box2D's I is about the body origin: COM inertia (scaled) + lumped armature + m c^2
    const float mass = s.mass * scale.mass[u];
    b2MassData md;
    md.mass = mass;
    md.center = w.com_local[u];
    md.I =
        s.inertia * scale.inertia[u] + w.lumped_armature[u] + mass * w.com_local[u].LengthSquared();
    w.body[u]->SetMassData(&md);  // ignored for a static (welded) torso
    if (i > 0) w.damping[u] = s.damping * scale.damping[u - 1];
    for (int c = 0; c < s.capsule_count; ++c)
      w.fixtures[u][static_cast<std::size_t>(c)]->SetFriction(
          s.capsules[static_cast<std::size_t>(c)].friction * scale.friction[u + 1]);
  }
}

void PlanarRobot::set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  World& w = *w_;
  const ModelSpec& m = w.model;
  // forward kinematics down the tree (parents come first): angle, origin, origin velocity
  std::array<float, kMaxBodies> angle{}, omega{};
  std::array<b2Vec2, kMaxBodies> origin{}, velocity{};
  angle[0] = -qpos[2];
  omega[0] = -qvel[2];
  origin[0] = b2Vec2(w.origin0[0].x + qpos[0], qpos[1] + m.root_z_ref);
  velocity[0] = b2Vec2(qvel[0], qvel[1]);
  for (int i = 1; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto p = static_cast<std::size_t>(m.bodies[u].parent);
    const auto d = static_cast<std::size_t>(i + 2);
    angle[u] = angle[p] + w.sigma[u] * qpos[d];
    omega[u] = omega[p] + w.sigma[u] * qvel[d];
    const b2Vec2 r = rotate(angle[p], w.origin0[u] - w.origin0[p]);
    origin[u] = origin[p] + r;
    velocity[u] = velocity[p] + cross(omega[p], r);
  }
  // drop every contact (disable, teleport, enable), so none carries impulses or an order from
  // an earlier episode; the new ones are made by the zero-length step below
  for (int i = 0; i < m.body_count; ++i) w.body[static_cast<std::size_t>(i)]->SetEnabled(false);
  for (int i = 0; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    b2Body* b = w.body[u];
    b->SetTransform(origin[u], angle[u]);
    b->SetLinearVelocity(velocity[u] + cross(omega[u], rotate(angle[u], w.com_local[u])));
    b->SetAngularVelocity(omega[u]);
    if (b2Body* r = w.rotor[u]) {
      // the flywheel follows the hinge: angle sigma q, rate sigma qdot (the gear's constant is 0)
      const auto d = static_cast<std::size_t>(i + 2);
      r->SetTransform(r->GetPosition(), w.sigma[u] * qpos[d]);
      r->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
      r->SetAngularVelocity(w.sigma[u] * qvel[d]);
    }
  }
  for (int i = 0; i < m.body_count; ++i) w.body[static_cast<std::size_t>(i)]->SetEnabled(true);
  // a zero-length step makes the new contacts and empties the broad phase's move buffer (which
  // would otherwise grow with every set_state between two steps); it integrates nothing
  w.world.Step(0.0f, w.velocity_iterations, w.position_iterations);
  w.cold = true;
}

void PlanarRobot::get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
  const World& w = *w_;
  const ModelSpec& m = w.model;
  const b2Body* torso = w.body[0];
  const b2Vec2 p = torso->GetPosition();
  const b2Vec2 v = torso->GetLinearVelocityFromLocalPoint(b2Vec2(0.0f, 0.0f));  // origin, not COM
  qpos[0] = p.x - w.origin0[0].x;
  qpos[1] = p.y - m.root_z_ref;
  qpos[2] = -torso->GetAngle();
  qvel[0] = v.x;
  qvel[1] = v.y;
  qvel[2] = -torso->GetAngularVelocity();
  for (int i = 1; i < m.body_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const b2Body* child = w.body[u];
    const b2Body* parent = w.body[static_cast<std::size_t>(m.bodies[u].parent)];
    qpos[u + 2] = w.sigma[u] * (child->GetAngle() - parent->GetAngle());
    qvel[u + 2] = w.sigma[u] * (child->GetAngularVelocity() - parent->GetAngularVelocity());
  }
}

void PlanarRobot::step(std::span<const float> ctrl) noexcept {
  World& w = *w_;
  for (int s = 0; s < w.substeps; ++s) {
    w.apply_torques(ctrl);
    if (w.cold) w.world.SetWarmStarting(false);  // zero the joints' and contacts' stored impulses
    w.world.Step(w.h, w.velocity_iterations, w.position_iterations);
    if (w.cold) {
      w.world.SetWarmStarting(true);
      w.cold = false;
    }
  }
}

float PlanarRobot::root_x() const noexcept {
  return w_->body[0]->GetPosition().x - w_->origin0[0].x;
}

int PlanarRobot::touching_contacts() const noexcept {
  int n = 0;
  for (const b2Contact* c = w_->world.GetContactList(); c; c = c->GetNext())
    n += c->IsTouching() ? 1 : 0;
  return n;
}

float PlanarRobot::max_joint_gap() const noexcept {
  float gap = 0.0f;
  for (int j = 0; j < w_->model.joint_count(); ++j) {
    const b2RevoluteJoint* jt = w_->joint[static_cast<std::size_t>(j)];
    gap = std::max(gap, (jt->GetAnchorA() - jt->GetAnchorB()).Length());
  }
  return gap;
}

}  // namespace csro::envs::box2d
