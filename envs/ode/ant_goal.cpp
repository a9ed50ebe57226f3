#include "envs/ode/ant_goal.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/ode/ode_init.hpp"

namespace csro::envs::ode {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kZ = 0.75;  // torso height at qpos0; every leg is horizontal there

std::array<float, AntGoal::kQposDim> qpos0() {
  std::array<float, AntGoal::kQposDim> q{};
  q[2] = static_cast<float>(kZ);
  q[3] = 1.0f;
  return q;
}

}  // namespace

RobotSpec3d AntGoal::model() {
  RobotSpec3d s;
  s.ode_body_count = 9;
  s.density = 5.0;
  s.margin = 0.01;  // MuJoCo's geom margin: the ant rests about 1 cm up
  s.floor_friction = 1.0;
  s.self_collision = false;  // conaffinity 0: robot-floor only
  s.contact_mass = 0.25;     // about a quarter of the ant per foot
  s.substeps = 20;           // spec 7.5: 20 x 2.5 ms per 0.05 s control period
  s.substep = 0.0025;
  s.actuator_count = kActDim;
  s.root_origin = {0.0, 0.0, kZ};
  s.mj_to_ode.push_back(0);
  s.geoms.push_back({true, {0.0, 0.0, kZ}, {}, 0.25, 0});  // torso sphere
  // legs 1..4 = front_left (+,+), front_right (-,+), back (-,-), right_back (+,-) (spec 3.4)
  constexpr double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
  // ankle axes and ranges (deg) per leg; hips all about +z in [-30, 30]
  constexpr double ax[4] = {-1, 1, -1, 1};
  constexpr double lo[4] = {30, -70, -70, 30}, hi[4] = {70, -30, -30, 70};
  constexpr int hip_act[4] = {2, 4, 6, 0};  // actuators (hip_4, ankle_4, hip_1, ankle_1, ...)
  for (int l = 0; l < 4; ++l) {
    const int leg = 1 + 3 * l, aux = leg + 1, shin = leg + 2;  // MuJoCo bodies, 0-based
    const int thigh_ode = 1 + 2 * l, shin_ode = 2 + 2 * l;
    s.mj_to_ode.push_back(0);  // the *_leg body is welded to the torso
    s.mj_to_ode.push_back(thigh_ode);
    s.mj_to_ode.push_back(shin_ode);
    const Vec3 p0{0.0, 0.0, kZ}, p1{0.2 * sx[l], 0.2 * sy[l], kZ}, p2{0.4 * sx[l], 0.4 * sy[l], kZ},
        p3{0.8 * sx[l], 0.8 * sy[l], kZ};
    s.geoms.push_back({false, p0, p1, 0.08, leg});
    s.geoms.push_back({false, p1, p2, 0.08, aux});
    s.geoms.push_back({false, p2, p3, 0.08, shin});
    HingeSpec3d hip;
    hip.child = thigh_ode;
    hip.parent = 0;
    hip.anchor = p1;
    hip.axis = {0.0, 0.0, 1.0};
    hip.lo = -30 * kDeg;
    hip.hi = 30 * kDeg;
    hip.damping = 1.0;
    hip.armature = 1.0;
    hip.gear = 150.0;
    hip.actuator = hip_act[l];
    HingeSpec3d ankle = hip;
    ankle.child = shin_ode;
    ankle.parent = thigh_ode;
    ankle.anchor = p2;
    ankle.axis = {ax[l] / std::numbers::sqrt2, 1.0 / std::numbers::sqrt2, 0.0};
    ankle.lo = lo[l] * kDeg;
    ankle.hi = hi[l] * kDeg;
    ankle.actuator = hip_act[l] + 1;
    s.hinges.push_back(hip);
    s.hinges.push_back(ankle);
  }
  return s;
}

AntGoal::AntGoal(const TaskFamily& family, const Robot3dOptions& options) : robot_(model(), options) {
  if (family.n_tasks < 1) throw std::invalid_argument("ant_goal: n_tasks must be at least 1");
  goals_ = ant_goals(family);
  set_task(0);
}

void AntGoal::set_task(int task) noexcept {
  task_ = task;
  steps_ = 0;
  const std::array<float, kQposDim> q = qpos0();
  const std::array<float, kQvelDim> v{};
  robot_.set_state(q, v);
}

void AntGoal::set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  robot_.set_state(qpos, qvel);
}

AntGoal::Obs AntGoal::reset(UniformSource noise) noexcept {
  ensure_ode_ready();
  std::array<float, kQposDim> q = qpos0();
  std::array<float, kQvelDim> v{};
  for (float& x : q) x += uniform_noise(noise, -0.1f, 0.1f);
  for (float& x : v) x = 0.1f * normal_noise(noise);
  robot_.set_state(q, v);  // normalises the quaternion as MuJoCo's integrator does
  steps_ = 0;
  return observe();
}

AntGoal::Obs AntGoal::observe() const noexcept {
  std::array<float, kQposDim> q{};
  std::array<float, kQvelDim> v{};
  robot_.get_state(q, v);
  Obs obs;
  for (int i = 0; i < kQposDim; ++i) obs[i] = q[static_cast<std::size_t>(i)];
  for (int i = 0; i < kQvelDim; ++i) obs[kQposDim + i] = v[static_cast<std::size_t>(i)];
  return obs;
}

StepResult<AntGoal::kObsDim> AntGoal::step(const Act& action) noexcept {
  ensure_ode_ready();
  std::array<float, kActDim> ctrl{};
  double ctrl_sq = 0.0;
  for (int i = 0; i < kActDim; ++i) {
    const float u = denormalize_action(action[i], -1.0f, 1.0f);
    ctrl[static_cast<std::size_t>(i)] = u;
    ctrl_sq += static_cast<double>(u) * u;
  }
  robot_.step(ctrl);
  ++steps_;
  StepResult<kObsDim> out;
  out.obs = observe();
  const Vec3 p = robot_.root_origin();
  const float* g = &goals_[2 * static_cast<std::size_t>(task_)];
  // contact cost: 0.5e-3 * sum(clip(cfrc_ext)^2) with cfrc_ext = 0 (CSRO parity)
  out.reward = static_cast<float>(-(std::abs(p.x - g[0]) + std::abs(p.y - g[1])) - kCtrlCost * ctrl_sq);
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs::ode
