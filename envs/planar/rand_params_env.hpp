// Hopper- and Walker-Rand-Params (rand_param_envs hopper/walker2d_rand_params.py;
// environments.md 2.5-2.7), once for every physics backend: each task scales the robot's body
// masses, inertias, joint damping and friction by its own multipliers; the reward is forward
// progress plus an alive bonus,
//   r = (x_after - x_before) / dt + 1 - 1e-3 * sum(a^2),   dt = 0.016 s,
// paid on every step including the terminal one, and an episode ends when the robot leaves its
// healthy range (Spec::healthy) or at 200 steps. Observation: qpos[1:] (torso height absolute)
// then clip(qvel, -10, 10). Reset: qpos0 + U(-0.005, 0.005) on every qpos and qvel.
//
// The family is always sampled (the reference has no grid for it; TaskFamily::randomize is not
// read): n_tasks parameter sets from numpy's generator seeded with TaskFamily::seed, so the
// default 1234 gives CSRO's own sets (rand_params.hpp).
//
// Robot is a backend's planar robot (box2d::PlanarRobot, ode::PlanarRobot, mujoco::PlanarRobot):
// built from a ModelSpec and its Robot::Options, with set_scale for the task's multipliers; the
// state is read for the reward and the healthy test in its own scalar (envs/common/task_robot.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "envs/common/reset_noise.hpp"
#include "envs/common/task_robot.hpp"
#include "envs/env.hpp"
#include "envs/planar/controls.hpp"
#include "envs/planar/planar_model.hpp"
#include "envs/planar/rand_params.hpp"

namespace csro::envs {

// Spec (HopperSpec, WalkerSpec below) is what every backend of the robot shares: kName, the
// model, the healthy range, the learner's shape and how the report shows its tasks.
template <class Spec, class Robot>
class RandParamsEnvOn : public Spec {
 public:
  static constexpr const ModelSpec& kModel = Spec::kModel;
  static constexpr int kDofs = kModel.dof_count();
  static constexpr std::string_view kBackend = Robot::kBackend;
  static constexpr int kObsDim = 2 * kDofs - 1;
  static constexpr int kActDim = kModel.joint_count();
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = rand_param_dim(kModel);
  static constexpr int kQposDim = kDofs, kQvelDim = kDofs;
  static constexpr double kAliveBonus = 1.0;
  static constexpr double kCtrlCost = 1e-3;
  static constexpr float kVelocityClip = 10.0f;
  static constexpr float kResetNoise = 0.005f;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;
  using Scalar = RobotScalar<Robot>;
  using State = std::array<Scalar, kDofs>;
  using Options = typename Robot::Options;

  RandParamsEnvOn() : RandParamsEnvOn(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config); `options` is for tests and benchmarks.
  explicit RandParamsEnvOn(const TaskFamily& family, const Options& options = {})
      : robot_(kModel, options) {
    if (family.n_tasks < 1)
      throw std::invalid_argument(std::string(Spec::kName) + ": n_tasks must be at least 1");
    scales_ = sample_rand_params(kModel, family.n_tasks, family.seed);
    params_.resize(scales_.size() * kTaskParamDim);
    for (std::size_t t = 0; t < scales_.size(); ++t)
      flatten_rand_params(kModel, scales_[t], params_.data() + t * kTaskParamDim);
    set_task(0);
  }

  int task_count() const noexcept { return static_cast<int>(scales_.size()); }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {params_.data() + static_cast<std::size_t>(task) * kTaskParamDim, kTaskParamDim};
  }
  const PhysicsScale& task_scale(int task) const noexcept {
    return scales_[static_cast<std::size_t>(task)];
  }

  // Installs the task's parameters and puts the robot back at qpos0 (rlkit's reset_task resets).
  void set_task(int task) noexcept {
    task_ = task;
    robot_.set_scale(scales_[static_cast<std::size_t>(task)]);
    start_episode(robot_, nominal(), State{});
    steps_ = 0;
  }

  Obs reset(UniformSource noise) noexcept {
    State qpos = nominal(), qvel{};
    for (Scalar& q : qpos) q += uniform_noise(noise, -kResetNoise, kResetNoise);
    for (Scalar& v : qvel) v = uniform_noise(noise, -kResetNoise, kResetNoise);
    start_episode(robot_, qpos, qvel);
    steps_ = 0;
    return observe(qpos, qvel);
  }

  StepResult<kObsDim> step(const Act& action) noexcept {
    std::array<float, kActDim> ctrl{};
    const double ctrl_sq = controls_of<kActDim>(action, ctrl);
    const double x_before = robot_.root_x();
    robot_.step(ctrl);
    ++steps_;
    State qpos{}, qvel{};
    robot_.get_state(qpos, qvel);
    StepResult<kObsDim> out;
    out.obs = observe(qpos, qvel);
    const double forward = (static_cast<double>(qpos[0]) - x_before) / kModel.control_dt();
    out.reward = static_cast<float>(forward + kAliveBonus - kCtrlCost * ctrl_sq);
    out.terminated = !Spec::healthy(qpos, qvel);
    out.truncated = steps_ >= kMaxSteps;
    return out;
  }
  int steps() const noexcept { return steps_; }

  // PhysicsEnv: the generalized state (spec 4.1), kQposDim = kQvelDim values each
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
    robot_.get_state(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
    robot_.set_state(qpos, qvel);
  }

  Robot& robot() noexcept { return robot_; }
  const Robot& robot() const noexcept { return robot_; }
  // qpos0: the torso at its absolute height, every joint at 0
  static State nominal() noexcept {
    State q{};
    q[1] = static_cast<Scalar>(kModel.bodies[0].origin_z - kModel.root_z_ref);
    return q;
  }
  static Obs observe(const State& qpos, const State& qvel) noexcept {
    constexpr auto clip = static_cast<Scalar>(kVelocityClip);
    Obs obs;
    for (int i = 1; i < kDofs; ++i)
      obs[i - 1] = static_cast<float>(qpos[static_cast<std::size_t>(i)]);
    for (int i = 0; i < kDofs; ++i)
      obs[kDofs - 1 + i] =
          static_cast<float>(std::clamp(qvel[static_cast<std::size_t>(i)], -clip, clip));
    return obs;
  }
  Obs observe() const noexcept {
    State qpos{}, qvel{};
    robot_.get_state(qpos, qvel);
    return observe(qpos, qvel);
  }

 private:
  Robot robot_;
  std::vector<PhysicsScale> scales_;
  std::vector<float> params_;
  int task_ = 0;
  int steps_ = 0;
};

// Hopper-Rand-Params (environments.md 2.5): 11 observations, 3 actions (gear 200).
struct HopperSpec {
  static constexpr std::string_view kName = "hopper_rand_params";
  static constexpr const ModelSpec& kModel = kHopper;
  static constexpr int kLatent = 20;
  static constexpr bool kNextObsInContext = true;
  static constexpr TaskScalar kTaskScalar = kFirstTaskParam;
  static constexpr bool kContextFigure = false;
  // rand_param_envs hopper: finite state, |qpos[2:]| and |qvel| < 100, height > 0.7, |rooty| < 0.2
  template <class State>
  static bool healthy(const State& qpos, const State& qvel) noexcept {
    for (std::size_t i = 0; i < qpos.size(); ++i) {
      if (!std::isfinite(qpos[i]) || !std::isfinite(qvel[i])) return false;
      if ((i >= 2 && !(std::abs(qpos[i]) < 100.0f)) || !(std::abs(qvel[i]) < 100.0f)) return false;
    }
    return qpos[1] > 0.7f && std::abs(qpos[2]) < 0.2f;
  }
};

// Walker-Rand-Params (environments.md 2.6): 17 observations, 6 actions (gear 100).
struct WalkerSpec {
  static constexpr std::string_view kName = "walker_rand_params";
  static constexpr const ModelSpec& kModel = kWalker;
  static constexpr int kLatent = 40;
  static constexpr bool kNextObsInContext = true;
  static constexpr TaskScalar kTaskScalar = kFirstTaskParam;
  static constexpr bool kContextFigure = false;
  // rand_param_envs walker2d: 0.8 < height < 2 and -1 < rooty < 1 (no finiteness/bound check)
  template <class State>
  static bool healthy(const State& qpos, const State&) noexcept {
    return qpos[1] > 0.8f && qpos[1] < 2.0f && qpos[2] > -1.0f && qpos[2] < 1.0f;
  }
};

}  // namespace csro::envs
