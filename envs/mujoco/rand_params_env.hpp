// Hopper- and Walker-Rand-Params on MuJoCo 2.2.2 (rand_param_envs hopper/walker2d_rand_params.py;
// environments.md 2.5-2.7): each task scales the compiled model's body_mass, body_inertia
// (principal index 1 = I_yy for every body of these models), dof_damping and geom_friction in
// place from an untouched copy, as rand_param_envs does (no recompile); the reward is forward
// progress plus an alive bonus,
//   r = (x_after - x_before) / dt + 1 - 1e-3 * sum(a^2),   dt = 0.004 s x 4,
// paid on every step including the terminal one; an episode ends when Spec::healthy fails or
// at 200 steps. Observation: qpos[1:] then clip(qvel, -10, 10). Reset: qpos0 + U(-0.005, 0.005)
// on every qpos then every qvel (the Box2D env's draw order). Tasks: the same parameter sets as
// the other backends (envs/planar/rand_params.hpp, seeded with TaskFamily::seed).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "envs/common/reset_noise.hpp"
#include "envs/env.hpp"
#include "envs/mujoco/models.hpp"
#include "envs/mujoco/sim.hpp"
#include "envs/planar/rand_params.hpp"

namespace csro::envs::mujoco {

template <class Spec>
class RandParamsEnv {
 public:
  static constexpr const ModelSpec& kModel = Spec::kModel;
  static constexpr int kDofs = kModel.dof_count();
  static constexpr std::string_view kName = Spec::kName;
  static constexpr std::string_view kBackend = "mujoco";
  static constexpr int kObsDim = 2 * kDofs - 1;
  static constexpr int kActDim = kModel.joint_count();
  static constexpr int kMaxSteps = 200;
  static constexpr int kTaskParamDim = rand_param_dim(kModel);
  static constexpr int kQposDim = kDofs, kQvelDim = kDofs;
  static constexpr int kFrameSkip = kModel.frame_skip;
  static constexpr double kAliveBonus = 1.0;
  static constexpr double kCtrlCost = 1e-3;
  static constexpr double kVelocityClip = 10.0;
  static constexpr float kResetNoise = 0.005f;
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;
  using State = std::array<double, kDofs>;

  RandParamsEnv() : RandParamsEnv(TaskFamily{}) {}
  // n_tasks >= 1 (the caller validates the config)
  explicit RandParamsEnv(const TaskFamily& family) : sim_(model_xml(Spec::kRobot), model_name(Spec::kRobot)) {
    if (family.n_tasks < 1) throw std::invalid_argument(std::string(kName) + ": n_tasks must be at least 1");
    const mjModel* m = sim_.model();
    // one geom per body plus the floor (geom 0), in the planar model's body order
    if (m->nq != kDofs || m->nv != kDofs || m->nu != kActDim || m->nbody != kModel.body_count + 1 ||
        m->ngeom != kModel.body_count + 1)
      throw std::logic_error(std::string(kName) + ": the MuJoCo model does not match the planar model spec");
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
  const PhysicsScale& task_scale(int task) const noexcept { return scales_[static_cast<std::size_t>(task)]; }

  // Installs the task's parameters and puts the robot back at qpos0 (rlkit's reset_task resets).
  void set_task(int task) noexcept {
    task_ = task;
    apply_scale(scales_[static_cast<std::size_t>(task)]);
    sim_.reset(nominal(), State{});
    steps_ = 0;
  }

  Obs reset(UniformSource noise) noexcept {
    State qpos = nominal(), qvel{};
    for (double& q : qpos) q += uniform_noise(noise, -kResetNoise, kResetNoise);
    for (double& v : qvel) v = uniform_noise(noise, -kResetNoise, kResetNoise);
    sim_.reset(qpos, qvel);
    steps_ = 0;
    return observe();
  }

  StepResult<kObsDim> step(const Act& action) noexcept {
    mjData* d = sim_.data();
    const double ctrl_sq = write_controls<kActDim>(d, action, -1.0f, 1.0f);
    const double x_before = d->qpos[0];
    sim_.step(kFrameSkip);
    ++steps_;
    StepResult<kObsDim> out;
    out.obs = observe();
    const double forward = (d->qpos[0] - x_before) / dt();
    out.reward = static_cast<float>(forward + kAliveBonus - kCtrlCost * ctrl_sq);
    out.terminated = !Spec::healthy(d->qpos, d->qvel);
    out.truncated = steps_ >= kMaxSteps;
    return out;
  }
  int steps() const noexcept { return steps_; }

  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept { sim_.get_state(qpos, qvel); }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept { sim_.set_state(qpos, qvel); }

  double dt() const noexcept { return sim_.model()->opt.timestep * kFrameSkip; }
  Sim& sim() noexcept { return sim_; }
  // qpos0: rootz carries ref 1.25 (the absolute torso height), every other dof 0
  static State nominal() noexcept {
    State q{};
    q[1] = kModel.bodies[0].origin_z;
    return q;
  }
  Obs observe() const noexcept {
    const mjData* d = sim_.data();
    Obs obs;
    for (int i = 1; i < kDofs; ++i) obs[i - 1] = static_cast<float>(d->qpos[i]);
    for (int i = 0; i < kDofs; ++i)
      obs[kDofs - 1 + i] = static_cast<float>(std::clamp(d->qvel[i], -kVelocityClip, kVelocityClip));
    return obs;
  }

 private:
  // spec 2.7 / 6: multipliers on the nominal arrays. Body b > 0 is planar body b - 1, geom 0 the
  // floor, geom g > 0 the capsule of planar body g - 1, dof 3 + j the hinge j.
  void apply_scale(const PhysicsScale& s) noexcept {
    mjModel* m = sim_.model();
    const mjModel* m0 = sim_.nominal();
    for (int b = 1; b < m->nbody; ++b) {
      const auto k = static_cast<std::size_t>(b - 1);
      m->body_mass[b] = m0->body_mass[b] * s.mass[k];
      m->body_inertia[3 * b + 1] = m0->body_inertia[3 * b + 1] * s.inertia[k];
    }
    for (int j = 0; j < kActDim; ++j) m->dof_damping[3 + j] = m0->dof_damping[3 + j] * s.damping[static_cast<std::size_t>(j)];
    for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] = m0->geom_friction[3 * g] * s.friction[static_cast<std::size_t>(g)];
  }

  Sim sim_;
  std::vector<PhysicsScale> scales_;
  std::vector<float> params_;
  int task_ = 0;
  int steps_ = 0;
};

}  // namespace csro::envs::mujoco
