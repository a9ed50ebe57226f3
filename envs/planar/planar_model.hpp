// The three planar MuJoCo robots as plain numbers (environments.md section 3, as MuJoCo 2.2.2
// compiles the gym / rand_param_envs XMLs): bodies in tree order with their capsules, COM, mass,
// inertia and the hinge that joins each to its parent. Everything is in MuJoCo world coordinates
// at qpos0, (x, z); the Box2D builder (planar_robot.hpp) maps (x, z) to (x, y).
#pragma once

#include <array>
#include <string_view>

namespace csro::envs {

inline constexpr int kMaxBodies = 7;
inline constexpr int kMaxJoints = kMaxBodies - 1;
inline constexpr int kMaxDofs = kMaxJoints + 3;  // rootx, rootz, rooty, then one per joint

struct CapsuleSpec {
  float x0, z0, x1, z1;  // segment end points (world, qpos0)
  float radius;
  float friction;  // sliding coefficient (geom_friction[0])
};

// Body 0 is the torso on the three root dofs; body i > 0 hangs on a hinge at its frame origin.
struct BodySpec {
  std::string_view name;
  int parent;                // index of the parent body; -1 for the torso
  float origin_x, origin_z;  // body frame origin = joint anchor (world, qpos0)
  float com_x, com_z;
  float mass;     // kg
  float inertia;  // I_yy about the COM, kg m^2
  std::array<CapsuleSpec, 2> capsules;
  int capsule_count;
  // the hinge to the parent (unused for the torso)
  float axis_y;              // MuJoCo hinge axis y component: +1 (cheetah) or -1 (hopper, walker)
  float range_lo, range_hi;  // MuJoCo joint range, rad
  float stiffness, damping, armature, gear;
};

struct ModelSpec {
  std::string_view name;
  int body_count;
  std::array<BodySpec, kMaxBodies> bodies;
  double timestep;  // MuJoCo timestep, s
  int frame_skip;   // control period dt = timestep * frame_skip
  float
      root_z_ref;  // qpos[1] = torso origin z - root_z_ref (cheetah 0.7; hopper/walker 0: absolute)
  float floor_friction;
  bool self_collision;  // hopper: non-adjacent bodies collide (frictionless, condim 1)
  // Box2D stepping: sub-steps per control period (one per MuJoCo step, so the sub-step is
  // MuJoCo's timestep) and solver iterations per sub-step (position iterations stop early once
  // the joints and contacts are within Box2D's slop); see README.md for the measurements
  int substeps;
  int velocity_iterations;
  int position_iterations;

  constexpr int joint_count() const { return body_count - 1; }
  constexpr int dof_count() const { return body_count + 2; }
  constexpr double control_dt() const { return timestep * frame_skip; }
};

namespace detail {
inline constexpr float kDeg = 3.14159265358979323846f / 180.0f;

constexpr BodySpec root(std::string_view name, float ox, float oz, float cx, float cz, float m,
                        float i, std::array<CapsuleSpec, 2> caps, int n) {
  return {name, -1, ox, oz, cx, cz, m, i, caps, n, 0, 0, 0, 0, 0, 0, 0};
}
constexpr BodySpec link(std::string_view name, int parent, float ox, float oz, float cx, float cz,
                        float m, float i, CapsuleSpec cap, float axis_y, float lo, float hi,
                        float k, float d, float a, float gear) {
  return {name, parent, ox, oz, cx, cz, m, i, {cap, cap}, 1, axis_y, lo, hi, k, d, a, gear};
}
}  // namespace detail

// gym half_cheetah.xml (section 3.1): Euler 0.01 x 5, springs toward 0, armature 0.1, mu 0.4,
// robot-floor contacts only.
inline constexpr ModelSpec kCheetah = [] {
  using detail::link;
  constexpr float r = 0.046f, mu = 0.4f, a = 0.1f;
  ModelSpec m{};
  m.name = "half_cheetah";
  m.body_count = 7;
  m.bodies[0] = detail::root("torso", 0.0f, 0.7f, 0.1524f, 0.7254f, 6.25021f, 0.897118f,
                             {CapsuleSpec{-0.5f, 0.7f, 0.5f, 0.7f, r, mu},
                              CapsuleSpec{0.4854f, 0.7033f, 0.7146f, 0.8967f, r, mu}},
                             2);
  m.bodies[1] =
      link("bthigh", 0, -0.5f, 0.7f, -0.40f, 0.570f, 1.54351f, 0.0168443f,
           {-0.4887f, 0.6847f, -0.3113f, 0.4553f, r, mu}, 1, -0.52f, 1.05f, 240, 6, a, 120);
  m.bodies[2] =
      link("bshin", 1, -0.34f, 0.45f, -0.48f, 0.380f, 1.58745f, 0.0182674f,
           {-0.3455f, 0.4465f, -0.6145f, 0.3135f, r, mu}, 1, -0.785f, 0.785f, 180, 4.5f, a, 90);
  m.bodies[3] =
      link("bfoot", 2, -0.62f, 0.31f, -0.59f, 0.213f, 1.09540f, 0.00635242f,
           {-0.5649f, 0.1224f, -0.6151f, 0.3036f, r, mu}, 1, -0.4f, 0.785f, 120, 3, a, 60);
  m.bodies[4] =
      link("fthigh", 0, 0.5f, 0.7f, 0.43f, 0.580f, 1.43808f, 0.0137396f,
           {0.3639f, 0.4646f, 0.4961f, 0.6954f, r, mu}, 1, -1.0f, 0.7f, 180, 4.5f, a, 120);
  m.bodies[5] = link("fshin", 4, 0.36f, 0.46f, 0.425f, 0.370f, 1.20084f, 0.00822211f,
                     {0.4849f, 0.2825f, 0.3651f, 0.4575f, r, mu}, 1, -1.2f, 0.87f, 120, 3, a, 60);
  m.bodies[6] = link("ffoot", 5, 0.49f, 0.28f, 0.535f, 0.210f, 0.88452f, 0.00352911f,
                     {0.5745f, 0.1522f, 0.4955f, 0.2678f, r, mu}, 1, -0.5f, 0.5f, 60, 1.5f, a, 30);
  m.timestep = 0.01;
  m.frame_skip = 5;
  m.root_z_ref = 0.7f;
  m.floor_friction = mu;
  m.self_collision = false;
  m.substeps = 5;
  m.velocity_iterations = 10;
  m.position_iterations = 6;
  return m;
}();

// rand_param_envs hopper.xml (section 3.2): RK4 0.004 x 4, armature 1, damping 1, foot mu 2,
// floor mu 1, self-collision between non-adjacent bodies (frictionless).
inline constexpr ModelSpec kHopper = [] {
  using detail::kDeg;
  using detail::link;
  constexpr float mu = 0.9f;
  ModelSpec m{};
  m.name = "hopper";
  m.body_count = 4;
  m.bodies[0] = detail::root("torso", 0.0f, 1.25f, 0.0f, 1.25f, 3.66519f, 0.0692459f,
                             {CapsuleSpec{0, 1.05f, 0, 1.45f, 0.05f, mu}, {}}, 1);
  m.bodies[1] = link("thigh", 0, 0, 1.05f, 0, 0.825f, 4.05789f, 0.0932988f,
                     {0, 0.6f, 0, 1.05f, 0.05f, mu}, -1, -150 * kDeg, 0, 0, 1, 1, 200);
  m.bodies[2] = link("leg", 1, 0, 0.6f, 0, 0.35f, 2.78136f, 0.0723025f,
                     {0, 0.1f, 0, 0.6f, 0.04f, mu}, -1, -150 * kDeg, 0, 0, 1, 1, 200);
  m.bodies[3] =
      link("foot", 2, 0, 0.1f, 0.065f, 0.1f, 5.31557f, 0.103523f,
           {-0.13f, 0.1f, 0.26f, 0.1f, 0.06f, 2.0f}, -1, -45 * kDeg, 45 * kDeg, 0, 1, 1, 200);
  m.timestep = 0.004;
  m.frame_skip = 4;
  m.root_z_ref = 0.0f;
  m.floor_friction = 1.0f;
  m.self_collision = true;
  m.substeps = 4;
  m.velocity_iterations = 10;
  m.position_iterations = 6;
  return m;
}();

// rand_param_envs walker2d.xml (section 3.3): RK4 0.004 x 4, armature 0.01, damping 0.1, two
// coincident legs, left foot mu 1.9, robot-floor contacts only.
inline constexpr ModelSpec kWalker = [] {
  using detail::kDeg;
  using detail::link;
  constexpr float mu = 0.9f, d = 0.1f, a = 0.01f;
  ModelSpec m{};
  m.name = "walker2d";
  m.body_count = 7;
  m.bodies[0] = detail::root("torso", 0.0f, 1.25f, 0.0f, 1.25f, 3.66519f, 0.0692459f,
                             {CapsuleSpec{0, 1.05f, 0, 1.45f, 0.05f, mu}, {}}, 1);
  for (int side = 0; side < 2; ++side) {
    const int b = 1 + 3 * side;
    m.bodies[b] = link(side ? "thigh_left" : "thigh", 0, 0, 1.05f, 0, 0.825f, 4.05789f, 0.0932988f,
                       {0, 0.6f, 0, 1.05f, 0.05f, mu}, -1, -150 * kDeg, 0, 0, d, a, 100);
    m.bodies[b + 1] = link(side ? "leg_left" : "leg", b, 0, 0.6f, 0, 0.35f, 2.78136f, 0.0723025f,
                           {0, 0.1f, 0, 0.6f, 0.04f, mu}, -1, -150 * kDeg, 0, 0, d, a, 100);
    m.bodies[b + 2] = link(side ? "foot_left" : "foot", b + 1, 0, 0.1f, 0.1f, 0.1f, 3.16673f,
                           0.0239977f, {0, 0.1f, 0.2f, 0.1f, 0.06f, side ? 1.9f : mu}, -1,
                           -45 * kDeg, 45 * kDeg, 0, d, a, 100);
  }
  m.timestep = 0.004;
  m.frame_skip = 4;
  m.root_z_ref = 0.0f;
  m.floor_friction = 0.7f;
  m.self_collision = false;
  m.substeps = 4;
  m.velocity_iterations = 10;
  m.position_iterations = 6;
  return m;
}();

// Per-task multipliers on the nominal model (rand-params, spec 2.7); 1 everywhere = nominal.
struct PhysicsScale {
  std::array<float, kMaxBodies> mass;          // per body
  std::array<float, kMaxBodies> inertia;       // per body, on I_yy about the COM
  std::array<float, kMaxJoints> damping;       // per hinge (body i's hinge is i - 1)
  std::array<float, kMaxBodies + 1> friction;  // [0] the floor, [1 + i] body i's capsules
  static PhysicsScale nominal() noexcept {
    PhysicsScale s;
    s.mass.fill(1.0f);
    s.inertia.fill(1.0f);
    s.damping.fill(1.0f);
    s.friction.fill(1.0f);
    return s;
  }
};

}  // namespace csro::envs
