// The environment interface every task family implements (point robot, Box2D, ODE, MuJoCo).
//
// An environment is a type with compile-time sizes, checked by the Env concept below, so learners
// are templates over it and every tensor shape is known at compile time. Actions arrive in the
// algorithm's normalised box [-1, 1]^A; each env maps them to its own box the way rlkit's
// NormalizedBoxEnv does (lb + (a + 1) / 2 * (ub - lb), then clip), see environments.md section 1.
// Tasks are indices into a table the env builds from its family's rule at construction, which is
// the only allocation; set_task/reset/step allocate nothing.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <Eigen/Core>

namespace csro::envs {

template <int N>
using VecF = Eigen::Matrix<float, N, 1>;

template <int ObsDim>
struct StepResult {
  VecF<ObsDim> obs;
  float reward = 0.0f;
  bool terminated = false;  // the task's own end (a fall); no bootstrapping past it
  bool truncated = false;   // the time limit (max_steps) was reached
};

// What defines a task family beyond the env type: how many tasks, and whether their parameters
// are sampled (rand-params, random goals) from `seed` or laid on the family's even grid. Built
// from [env] by the pipeline; envs read only this, never the config.
struct TaskFamily {
  int n_tasks = 40;
  bool randomize = false;     // env.randomize_tasks
  std::uint64_t seed = 1234;  // env.task_seed: the family's own sampler, not util.seed
};

// The deterministic source of reset noise: a function returning uniforms in [0, 1), so envs do
// not depend on the engine's RNG type.
struct UniformSource {
  void* state;
  float (*next)(void* state);
  float operator()() const { return next(state); }
};

template <class... E>
struct TypeList {};

// The one number the report's latent plot colours a task by, and its axis label: `of` reads the
// first `reads` values of a task's task_params(). Each robot names its own (envs/robots.hpp).
struct TaskScalar {
  std::string_view label;
  std::size_t reads;
  double (*of)(std::span<const double> params);
};
inline constexpr TaskScalar kFirstTaskParam{"first task parameter", 1,
                                            [](std::span<const double> p) { return p[0]; }};

template <class E>
concept Env = std::constructible_from<E, const TaskFamily&> &&
    requires(E env, const E& cenv, int task, const typename E::Act& act, UniformSource noise) {
  { E::kName } -> std::convertible_to<std::string_view>;
  { E::kBackend } -> std::convertible_to<std::string_view>;  // "none", "box2d", "ode", "mujoco"
  { E::kObsDim } -> std::convertible_to<int>;
  { E::kActDim } -> std::convertible_to<int>;
  { E::kMaxSteps } -> std::convertible_to<int>;
  { E::kTaskParamDim } -> std::convertible_to<int>;
  requires std::same_as<typename E::Obs, VecF<E::kObsDim>>;
  requires std::same_as<typename E::Act, VecF<E::kActDim>>;
  { cenv.task_count() } -> std::convertible_to<int>;
  { cenv.task() } -> std::convertible_to<int>;
  // the numbers that define a task (goal, target velocity, ...), for datasets and reports
  { cenv.task_params(task) } -> std::same_as<std::span<const float>>;
  { env.set_task(task) } -> std::same_as<void>;
  { env.reset(noise) } -> std::same_as<typename E::Obs>;
  { env.step(act) } -> std::same_as<StepResult<E::kObsDim>>;
  { cenv.steps() } -> std::convertible_to<int>;
};

// A simulated robot, beyond Env: its state in MuJoCo's generalized coordinates (environments.md
// 4.1: qpos, qvel in MuJoCo's order and signs, free-joint angular velocity in the body frame), so
// `csro compare` can start every backend from one state and compare trajectories. set_state
// teleports the robot mid-episode (the step count and task stay).
template <class E>
concept PhysicsEnv = Env<E> &&
    requires(E env, const E& cenv, std::span<float> out, std::span<const float> in) {
  { E::kQposDim } -> std::convertible_to<int>;
  { E::kQvelDim } -> std::convertible_to<int>;
  { cenv.get_state(out, out) } -> std::same_as<void>;
  { env.set_state(in, in) } -> std::same_as<void>;
};

// rlkit NormalizedBoxEnv: [-1, 1] -> [lb, ub], then clip (in double, as numpy does).
inline float denormalize_action(float a, float lb, float ub) {
  double x = lb + (static_cast<double>(a) + 1.0) * 0.5 * (static_cast<double>(ub) - lb);
  x = x < lb ? lb : (x > ub ? ub : x);
  return static_cast<float>(x);
}

// CSRO's train/eval split with interpolation (launch_experiment.py, spec csro-algorithm.md 6.3):
// gap = floor(n_train / n_eval) + 1, eval task k = k * gap + 2; the rest train.
// For 40 tasks, 30/10: eval {2, 6, ..., 38}. Returns false if the split does not fit n_tasks.
bool interpolated_split(int n_tasks, int n_train, int n_eval, std::span<int> train_out,
                        std::span<int> eval_out);

}  // namespace csro::envs
