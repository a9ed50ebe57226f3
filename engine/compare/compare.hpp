// Cross-simulator comparison (`csro compare`): one task family on several physics backends.
//
//   (a) open-loop divergence: every backend starts from the same generalized state (the first
//       backend's reset, copied with set_state) and gets the same action sequence; per env step
//       the distance between each pair's states: joint angles (RMS over hinges), root position,
//       root orientation and velocities (RMS over qvel). Sequence 0 is the spec's reference trace
//       (qpos0, zero velocity, zero action: environments.md 4.5); sequences 1.. are random resets
//       with uniform random actions. The physics runs on through a fall (a hopper's termination)
//       so every curve has `horizon` steps.
//   (b) returns on each backend: a uniform random policy and, when given, a fixed trained policy
//       (the behaviour agents of a collection), on the config's test tasks, with the same reset
//       noise and the same random actions on every backend.
//   (c) the transfer gap, when given a finished `csro run`: its meta-trained encoder and policy
//       meta-tested (the three protocols, the run's own evaluation seeds) on every backend; on the
//       backend it was trained on this reproduces the run's results.json.
//
// The backends sit behind a virtual interface (Sim): speed does not matter here, and one
// comparison then needs one instantiation per env type, not one per pair.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/report/report.hpp"
#include "envs/env.hpp"

namespace csro::compare {

struct StepOut {
  float reward = 0.0f;
  bool terminated = false, truncated = false;
};

class Sim {
 public:
  virtual ~Sim() = default;
  virtual std::string_view backend() const noexcept = 0;
  virtual int qpos_dim() const noexcept = 0;
  virtual int qvel_dim() const noexcept = 0;
  virtual int obs_dim() const noexcept = 0;
  virtual int act_dim() const noexcept = 0;
  virtual int max_steps() const noexcept = 0;
  virtual void set_task(int task) = 0;
  virtual void reset(envs::UniformSource noise) = 0;
  virtual void get_state(std::span<float> qpos, std::span<float> qvel) const = 0;
  virtual void set_state(std::span<const float> qpos, std::span<const float> qvel) = 0;
  virtual StepOut step(std::span<const float> action) = 0;
  virtual std::span<const float> obs() const noexcept = 0;  // after the last reset or step
};

template <envs::PhysicsEnv E>
class SimOf final : public Sim {
 public:
  explicit SimOf(const envs::TaskFamily& family) : env_(family) {}
  std::string_view backend() const noexcept override { return E::kBackend; }
  int qpos_dim() const noexcept override { return E::kQposDim; }
  int qvel_dim() const noexcept override { return E::kQvelDim; }
  int obs_dim() const noexcept override { return E::kObsDim; }
  int act_dim() const noexcept override { return E::kActDim; }
  int max_steps() const noexcept override { return E::kMaxSteps; }
  void set_task(int task) override { env_.set_task(task); }
  void reset(envs::UniformSource noise) override { obs_ = env_.reset(noise); }
  void get_state(std::span<float> qpos, std::span<float> qvel) const override {
    env_.get_state(qpos, qvel);
  }
  void set_state(std::span<const float> qpos, std::span<const float> qvel) override {
    env_.set_state(qpos, qvel);
  }
  StepOut step(std::span<const float> action) override {
    typename E::Act a;
    for (int i = 0; i < E::kActDim; ++i) a[i] = action[static_cast<std::size_t>(i)];
    const auto r = env_.step(a);
    obs_ = r.obs;
    return {r.reward, r.terminated, r.truncated};
  }
  std::span<const float> obs() const noexcept override {
    return {obs_.data(), static_cast<std::size_t>(E::kObsDim)};
  }

 private:
  E env_;
  typename E::Obs obs_ = E::Obs::Zero();
};

// A deterministic policy: obs -> action in [-1, 1]^A.
using Policy = std::function<void(std::span<const float> obs, std::span<float> action)>;

struct Options {
  int sequences = 4;  // random open-loop sequences, besides the reference trace
  int horizon = 0;    // env steps per sequence; 0 = the env's max_steps
  int episodes = 5;   // per test task, for the returns
  std::uint64_t seed = 0;
  std::vector<int> tasks;  // the tasks returns are measured on (the config's test tasks)
};

// Per env step (index t = after step t + 1), one pair of backends.
struct Divergence {
  std::string a, b;
  std::vector<double> joint_rms, root_pos, root_angle, qvel_rms;
};

struct ReturnStats {
  std::string backend, policy;   // policy: "random" or "trained"
  std::vector<double> per_task;  // mean return per task of Options::tasks
  double mean = 0.0, std = 0.0;  // over every episode
  int episodes = 0;
};

// (c): one backend's meta-test of the run, mean over the test tasks per protocol.
struct TransferStats {
  std::string backend;
  double np_online = 0.0, offline = 0.0, prior = 0.0;
  std::vector<double> np_online_per_task;  // in the order of Transfer::tasks
};

struct Transfer {
  std::string run_dir, algo, trained_on;  // trained_on: the run's env.backend
  std::int64_t seed = 0;
  std::vector<int> tasks;                  // the run's test tasks
  std::vector<TransferStats> per_backend;  // in the order of Result::backends
  const TransferStats& source() const;     // the row of trained_on
};

struct Result {
  std::string env;
  std::vector<std::string> backends;
  int horizon = 0, sequences = 0;
  std::vector<Divergence> rest;                  // the reference trace (sequence 0)
  std::vector<Divergence> random;                // mean over the random sequences
  std::vector<std::vector<double>> rest_height;  // per backend: root height after each step
  std::vector<ReturnStats> returns;
  std::vector<int> tasks;
  std::optional<Transfer> transfer;
};

// sims: one per backend, all of the same env (same sizes), in the order the user gave.
// trained: the fixed policy per task, or nullptr for none.
Result run(const std::string& env, std::vector<std::unique_ptr<Sim>>& sims, const Options& opt,
           const std::function<Policy(int task)>* trained);

// The distances between two generalized states (spec 4.1 layouts: planar robots have
// qpos = qvel = (rootx, rootz, rooty, joints); free-root robots qpos = (xyz, quat wxyz, joints),
// qvel = (v, omega, joint rates)).
struct StateDistance {
  double joint_rms, root_pos, root_angle, qvel_rms;
};
StateDistance state_distance(std::span<const float> qpos_a, std::span<const float> qvel_a,
                             std::span<const float> qpos_b, std::span<const float> qvel_b);

nlohmann::json to_json(const Result& r);
// compare.md (as report.md) and its figures: divergence curves and the reference-trace heights.
report::ReportFiles to_report(const Result& r);

}  // namespace csro::compare
