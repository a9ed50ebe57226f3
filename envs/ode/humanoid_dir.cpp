#include "envs/ode/humanoid_dir.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/ode/ode_init.hpp"

namespace csro::envs::ode {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct JointRow {
  int child, parent;
  Vec3 anchor, axis;
  double lo, hi, k, d, a, gear;
  int actuator;
};

}  // namespace

RobotSpec3d HumanoidDir::model() {
  RobotSpec3d s;
  s.ode_body_count = 18;
  s.density = 1000.0;
  s.margin = 0.001;
  s.floor_friction = 1.0;    // max(floor 1, geoms 1)
  s.self_collision = true;   // contype = conaffinity = 1; body-body contacts are condim 1 (mu 0)
  s.contact_mass = 10.0;
  s.substeps = 6;            // spec 7.5: 6 x 2.5 ms per 0.015 s control period
  s.substep = 0.0025;
  s.actuator_count = kActDim;
  s.root_origin = {0.0, 0.0, 1.4};
  // MuJoCo bodies (0-based): torso, lwaist, pelvis, right thigh/shin/foot, left thigh/shin/foot,
  // right upper/lower arm, left upper/lower arm; ODE bodies: see the joint rows below
  s.mj_to_ode = {0, 2, 3, 6, 7, 7, 10, 11, 11, 13, 14, 16, 17};
  auto capsule = [&](int body, Vec3 a, Vec3 b, double r) { s.geoms.push_back({false, a, b, r, body}); };
  auto sphere = [&](int body, Vec3 a, double r) { s.geoms.push_back({true, a, {}, r, body}); };
  capsule(0, {0, -.07, 1.4}, {0, .07, 1.4}, .07);          // torso1
  sphere(0, {0, 0, 1.59}, .09);                            // head
  capsule(0, {-.01, -.06, 1.28}, {-.01, .06, 1.28}, .06);  // uwaist
  capsule(1, {-.01, -.06, 1.14}, {-.01, .06, 1.14}, .06);  // lwaist
  capsule(2, {-.0293, -.07, .9748}, {-.0293, .07, .9748}, .09);  // butt
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? -1.0 : 1.0;  // right, left
    const int base = 3 + 3 * side;
    capsule(base, {-.009, .1 * y, .935}, {-.0063, .09 * y, .595}, .06);
    capsule(base + 1, {-.0058, .09 * y, .532}, {-.0034, .09 * y, .232}, .049);
    sphere(base + 2, {-.003, .09 * y, .182}, .075);
  }
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? -1.0 : 1.0;
    const int base = 9 + 2 * side;
    capsule(base, {0, .17 * y, 1.46}, {.16, .33 * y, 1.30}, .04);
    capsule(base + 1, {.19, .34 * y, 1.29}, {.35, .18 * y, 1.45}, .031);
    sphere(base + 1, {.36, .17 * y, 1.46}, .04);
  }
  // spec 3.5, MuJoCo joint order; ODE children 1, 4, 5, 8, 9, 12, 15 are dummies
  const double s6 = std::sqrt(6.0), s2 = std::numbers::sqrt2;
  const JointRow rows[17] = {
      {1, 0, {-.0103, 0, 1.205}, {-.004, 0, 1}, -45, 45, 20, 5, .02, 100, 1},     // abdomen_z
      {2, 1, {-.0103, 0, 1.205}, {0, 1, 0}, -75, 30, 10, 5, .02, 100, 0},         // abdomen_y
      {3, 2, {-.0101, 0, 1.075}, {1, 0, .008}, -35, 35, 10, 5, .02, 100, 2},      // abdomen_x
      {4, 3, {-.009, -.1, .935}, {1, 0, .008}, -25, 5, 10, 5, .01, 100, 3},       // right_hip_x
      {5, 4, {-.009, -.1, .935}, {-.008, 0, 1}, -60, 35, 10, 5, .01, 100, 4},     // right_hip_z
      {6, 5, {-.009, -.1, .935}, {0, 1, 0}, -110, 20, 20, 5, .008, 300, 5},       // right_hip_y
      {7, 6, {-.006, -.09, .552}, {0, -1, 0}, -160, -2, 0, 1, .006, 200, 6},      // right_knee
      {8, 3, {-.009, .1, .935}, {-1, 0, -.008}, -25, 5, 10, 5, .01, 100, 7},      // left_hip_x
      {9, 8, {-.009, .1, .935}, {.008, 0, -1}, -60, 35, 10, 5, .01, 100, 8},      // left_hip_z
      {10, 9, {-.009, .1, .935}, {0, 1, 0}, -110, 20, 20, 5, .01, 300, 9},        // left_hip_y
      {11, 10, {-.006, .09, .552}, {0, -1, 0}, -160, -2, 1, 1, .006, 200, 10},    // left_knee
      {12, 0, {0, -.17, 1.46}, {2 / s6, 1 / s6, 1 / s6}, -85, 60, 1, 1, .0068, 25, 11},   // right_shoulder1
      {13, 12, {0, -.17, 1.46}, {0, -1 / s2, 1 / s2}, -85, 60, 1, 1, .0051, 25, 12},      // right_shoulder2
      {14, 13, {.18, -.35, 1.28}, {0, -1 / s2, 1 / s2}, -90, 50, 0, 1, .0028, 25, 13},    // right_elbow
      {15, 0, {0, .17, 1.46}, {2 / s6, -1 / s6, 1 / s6}, -60, 85, 1, 1, .0068, 25, 14},   // left_shoulder1
      {16, 15, {0, .17, 1.46}, {0, 1 / s2, 1 / s2}, -60, 85, 1, 1, .0051, 25, 15},        // left_shoulder2
      {17, 16, {.18, .35, 1.28}, {0, -1 / s2, -1 / s2}, -90, 50, 0, 1, .0028, 25, 16},    // left_elbow
  };
  for (const JointRow& r : rows) {
    HingeSpec3d h;
    h.child = r.child;
    h.parent = r.parent;
    h.anchor = r.anchor;
    h.axis = r.axis;
    h.lo = r.lo * kDeg;
    h.hi = r.hi * kDeg;
    h.stiffness = r.k;
    h.damping = r.d;
    h.armature = r.a;
    h.gear = r.gear;
    h.actuator = r.actuator;
    s.hinges.push_back(h);
  }
  return s;
}

HumanoidDir::HumanoidDir(const TaskFamily& family, const Robot3dOptions& options) : robot_(model(), options) {
  if (family.n_tasks < 1) throw std::invalid_argument("humanoid_dir: n_tasks must be at least 1");
  directions_ = humanoid_directions(family);
}

HumanoidDir::Obs HumanoidDir::reset(UniformSource noise) noexcept {
  ensure_ode_ready();
  std::array<float, kQposDim> q{};
  std::array<float, kQvelDim> v{};
  q[2] = 1.4f;
  q[3] = 1.0f;
  for (float& x : q) x += uniform_noise(noise, -0.01f, 0.01f);
  for (float& x : v) x = uniform_noise(noise, -0.01f, 0.01f);
  robot_.set_state(q, v);
  ctrl_.fill(0.0f);
  steps_ = 0;
  return observe();
}

HumanoidDir::Obs HumanoidDir::observe() const noexcept {
  std::array<float, kQposDim> q{};
  std::array<float, kQvelDim> v{};
  robot_.get_state(q, v);
  Obs obs = Obs::Zero();
  for (int i = 0; i < 22; ++i) obs[i] = q[static_cast<std::size_t>(i + 2)];
  for (int i = 0; i < kQvelDim; ++i) obs[22 + i] = v[static_cast<std::size_t>(i)];
  // cinert and cvel about c_root = the whole robot's COM (spec 4.2), MuJoCo body order; row 0
  // (the world) stays zero
  double croot[3];
  robot_.mass_center(croot);
  for (int b = 0; b < kBodies; ++b) {
    double com[3], inertia[6], omega[3], vcom[3];
    robot_.mj_body_kinematics(b, com, inertia, omega, vcom);
    const double m = robot_.mj_mass(b);
    const double d[3] = {com[0] - croot[0], com[1] - croot[1], com[2] - croot[2]};
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    // parallel axes: I_c = I_com + m (|d|^2 E - d d^T)
    const double ci[10] = {inertia[0] + m * (dd - d[0] * d[0]), inertia[1] + m * (dd - d[1] * d[1]),
                           inertia[2] + m * (dd - d[2] * d[2]), inertia[3] - m * d[0] * d[1],
                           inertia[4] - m * d[0] * d[2],        inertia[5] - m * d[1] * d[2],
                           m * d[0], m * d[1], m * d[2], m};
    for (int k = 0; k < 10; ++k) obs[45 + 10 * (b + 1) + k] = static_cast<float>(ci[k]);
    // the body-fixed point at c_root moves with v_com + omega x (c_root - com)
    const double r[3] = {-d[0], -d[1], -d[2]};
    const double vc[3] = {vcom[0] + omega[1] * r[2] - omega[2] * r[1], vcom[1] + omega[2] * r[0] - omega[0] * r[2],
                          vcom[2] + omega[0] * r[1] - omega[1] * r[0]};
    for (int k = 0; k < 3; ++k) {
      obs[185 + 6 * (b + 1) + k] = static_cast<float>(omega[k]);
      obs[185 + 6 * (b + 1) + 3 + k] = static_cast<float>(vc[k]);
    }
  }
  // qfrc_actuator: gear * ctrl on each hinge's dof, 0 on the free joint's six
  const RobotSpec3d& s = robot_.spec();
  for (std::size_t j = 0; j < s.hinges.size(); ++j)
    obs[static_cast<int>(269 + 6 + j)] =
        static_cast<float>(s.hinges[j].gear * ctrl_[static_cast<std::size_t>(s.hinges[j].actuator)]);
  // [292:376] cfrc_ext: zero, as MuJoCo >= 2.0 leaves it without mj_rnePostConstraint (CSRO parity)
  return obs;
}

StepResult<HumanoidDir::kObsDim> HumanoidDir::step(const Act& action) noexcept {
  ensure_ode_ready();
  double ctrl_sq = 0.0;
  for (int i = 0; i < kActDim; ++i) {
    const float u = denormalize_action(action[i], -kCtrlRange, kCtrlRange);
    ctrl_[static_cast<std::size_t>(i)] = u;
    ctrl_sq += static_cast<double>(u) * u;
  }
  double before[3], after[3];
  robot_.mass_center(before);
  robot_.step(ctrl_);
  robot_.mass_center(after);
  ++steps_;
  StepResult<kObsDim> out;
  out.obs = observe();
  const double dir = directions_[static_cast<std::size_t>(task_)];
  const double progress = (after[0] - before[0]) * std::cos(dir) + (after[1] - before[1]) * std::sin(dir);
  // 0.25 / timestep as the reference writes it; impact cost min(5e-7 sum(cfrc_ext^2), 10) = 0
  out.reward = static_cast<float>(0.25 * progress / kTimestep - 0.1 * ctrl_sq + 5.0);
  const float z = out.obs[0];
  out.terminated = z < 1.0f || z > 2.0f;
  out.truncated = !out.terminated && steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::ode
