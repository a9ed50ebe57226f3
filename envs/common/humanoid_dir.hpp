// Humanoid-Dir (CSRO rlkit/envs/humanoid_dir.py; environments.md 2.4, 3.5, 4.2), once for every
// 3D backend: gym's humanoid rewarded for moving its centre of mass along a direction theta,
//   r = 0.25 * (c_after - c_before) . (cos theta, sin theta) / 0.003 - 0.1 * sum(ctrl^2)
//       - min(5e-7 * sum(cfrc_ext^2), 10) + 5,
// c = the mass-weighted mean of the bodies' COMs (x, y), 0.003 = MuJoCo's timestep as the
// reference writes it (so 1.25 x the COM velocity over dt = 0.015), ctrl = 0.4 a (the env box is
// +-0.4), cfrc_ext = 0 on every backend (CSRO parity). Done when the torso height qpos[2] leaves
// (1, 2); truncated at 200 steps (also when done there). Observation (376): qpos[2:24] (22), qvel
// (23), cinert (14 x 10), cvel (14 x 6), qfrc_actuator (23), cfrc_ext (14 x 6), MuJoCo body order
// with the world's rows (spec 4.2). Reset: qpos0 + U(-0.01, 0.01) on all 24 (the quaternion too),
// then U(-0.01, 0.01) on the 23 qvel. set_task only sets the direction, as the reference's
// reset_task does (spec 1.6): the state, step count and episode go on until the next reset. Tasks:
// envs/common/goal_tasks.hpp.
//
// Robot is a backend's humanoid (ode::HumanoidRobot, mujoco::HumanoidRobot), built from its
// Robot::Options: get_state/set_state (MuJoCo order, floats and its own Scalar), step(ctrl),
// mass_center_xy(), and the blocks gym reads from mjData: com_blocks(cinert, cvel),
// actuator_forces(qfrc_actuator) and external_forces(cfrc_ext), in double.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/reset_noise.hpp"
#include "envs/common/task_robot.hpp"
#include "envs/env.hpp"

namespace csro::envs {

// What every backend's humanoid_dir shares (envs/robots.hpp): its config name, the learner's shape
// (spec 6.1) and how the report shows its tasks.
struct HumanoidDirSpec {
  static constexpr std::string_view kName = "humanoid_dir";
  static constexpr int kLatent = 20;
  static constexpr bool kNextObsInContext = false;
  static constexpr TaskScalar kTaskScalar = kFirstTaskParam;  // the direction
  static constexpr bool kContextFigure = false;
};

template <class Robot>
class HumanoidDirOn : public HumanoidDirSpec {
 public:
  static constexpr std::string_view kBackend = Robot::kBackend;
  static constexpr int kObsDim = 376;
  static constexpr int kActDim = 17;
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = 1;  // direction, rad
  static constexpr int kQposDim = 24, kQvelDim = 23;
  static constexpr int kBodies = 13;         // MuJoCo bodies without the world
  static constexpr int kRows = kBodies + 1;  // per-body blocks of the observation, world first
  static constexpr double kTimestep = 0.003;
  static constexpr float kCtrlRange = 0.4f;
  static constexpr double kForwardWeight = 0.25;
  static constexpr double kCtrlCost = 0.1;
  static constexpr double kImpactCost = 0.5e-6, kImpactCap = 10.0;
  static constexpr double kAliveBonus = 5.0;
  static constexpr float kResetNoise = 0.01f;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;
  using Options = typename Robot::Options;
  using Scalar = RobotScalar<Robot>;
  using Qpos = std::array<Scalar, kQposDim>;
  using Qvel = std::array<Scalar, kQvelDim>;
  // where the blocks start in the observation
  static constexpr int kCinert = 45, kCvel = kCinert + 10 * kRows, kQfrc = kCvel + 6 * kRows,
                       kCfrc = kQfrc + kQvelDim;
  static_assert(kCfrc + 6 * kRows == kObsDim);

  HumanoidDirOn() : HumanoidDirOn(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config); `options` is for tests and benchmarks.
  explicit HumanoidDirOn(const TaskFamily& family, const Options& options = {}) : robot_(options) {
    if (family.n_tasks < 1) throw std::invalid_argument("humanoid_dir: n_tasks must be at least 1");
    directions_ = humanoid_directions(family);
  }

  int task_count() const noexcept { return static_cast<int>(directions_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {&directions_[static_cast<std::size_t>(task)], 1};
  }
  void set_task(int task) noexcept { task_ = task; }

  Obs reset(UniformSource noise) noexcept {
    Qpos q = qpos0();
    Qvel v{};
    for (Scalar& x : q) x += uniform_noise(noise, -kResetNoise, kResetNoise);
    for (Scalar& x : v) x = uniform_noise(noise, -kResetNoise, kResetNoise);
    start_episode(robot_, q, v);
    steps_ = 0;
    return observe();
  }

  StepResult<kObsDim> step(const Act& action) noexcept {
    std::array<float, kActDim> ctrl{};
    double ctrl_sq = 0.0;
    for (int i = 0; i < kActDim; ++i) {
      const float u = denormalize_action(action[i], -kCtrlRange, kCtrlRange);
      ctrl[static_cast<std::size_t>(i)] = u;
      ctrl_sq += static_cast<double>(u) * u;
    }
    const std::array<double, 2> before = robot_.mass_center_xy();
    robot_.step(ctrl);
    const std::array<double, 2> after = robot_.mass_center_xy();
    ++steps_;
    StepResult<kObsDim> out;
    out.obs = observe();
    const double theta = directions_[static_cast<std::size_t>(task_)];
    const double forward =
        kForwardWeight *
        ((after[0] - before[0]) * std::cos(theta) + (after[1] - before[1]) * std::sin(theta)) /
        kTimestep;
    std::array<double, 6 * kRows> cfrc{};
    robot_.external_forces(cfrc);
    double impact_sq = 0.0;
    for (const double f : cfrc) impact_sq += f * f;
    out.reward = static_cast<float>(forward - kCtrlCost * ctrl_sq -
                                    std::min(kImpactCost * impact_sq, kImpactCap) + kAliveBonus);
    Qpos q{};
    Qvel v{};
    robot_.get_state(q, v);
    out.terminated = q[2] < Scalar(1) || q[2] > Scalar(2);
    // both flags on a fall at the last step, as the planar robots do: the reference's
    // collection (pytorch_sac not_done_no_max) bootstraps every time-limit step, fall or not
    out.truncated = steps_ >= kMaxSteps;
    return out;
  }
  int steps() const noexcept { return steps_; }

  // PhysicsEnv: the generalized state (spec 4.1)
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
    robot_.get_state(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
    robot_.set_state(qpos, qvel);
  }

  Robot& robot() noexcept { return robot_; }
  const Robot& robot() const noexcept { return robot_; }

  Obs observe() const noexcept {
    std::array<float, kQposDim> q{};
    std::array<float, kQvelDim> v{};
    robot_.get_state(q, v);
    Obs obs;
    for (int i = 0; i < kQposDim - 2; ++i) obs[i] = q[static_cast<std::size_t>(i + 2)];
    for (int i = 0; i < kQvelDim; ++i) obs[kQposDim - 2 + i] = v[static_cast<std::size_t>(i)];
    std::array<double, 10 * kRows> cinert{};
    std::array<double, 6 * kRows> cvel{}, cfrc{};
    std::array<double, kQvelDim> qfrc{};
    robot_.com_blocks(cinert, cvel);
    robot_.actuator_forces(qfrc);
    robot_.external_forces(cfrc);
    auto put = [&obs](int at, std::span<const double> block) {
      for (std::size_t i = 0; i < block.size(); ++i)
        obs[at + static_cast<int>(i)] = static_cast<float>(block[i]);
    };
    put(kCinert, cinert);
    put(kCvel, cvel);
    put(kQfrc, qfrc);
    put(kCfrc, cfrc);
    return obs;
  }

  // qpos0: torso origin at (0, 0, 1.4), identity quaternion, joints 0
  static Qpos qpos0() noexcept {
    Qpos q{};
    q[2] = static_cast<Scalar>(1.4);
    q[3] = 1;
    return q;
  }

 private:
  Robot robot_;
  std::vector<float> directions_;
  int task_ = 0;
  int steps_ = 0;
};

}  // namespace csro::envs
