// Meta-testing (spec 5): the three protocols (np_online, offline, prior) on every test task,
// cfg.algo.num_evals runs each, every run with its own RNG stream keyed by (seed, iteration,
// task, run), so results do not depend on what ran before or on the thread count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/collect/collect.hpp"
#include "engine/config/config.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/eval/latent_probe.hpp"
#include "engine/eval/protocols.hpp"
#include "engine/pipeline/task_data.hpp"

namespace csro::pipeline {

// The score of one protocol on one task: mean over runs of each run's last-episode return.
struct TaskScores {
  int task = 0;
  float by_protocol[3] = {0, 0, 0};  // indexed by eval::Protocol
};

struct EvalSummary {
  std::vector<TaskScores> per_task;
  float mean[3] = {0, 0, 0};  // indexed by eval::Protocol
  std::string jsonl;          // one line per (task, protocol, run)
  std::string trajectories;   // final evaluation only: one line per test task (np_online, run 0)
  std::string latents;        // final evaluation only: the latent probe (eval/latent_probe.hpp)

  float mean_of(eval::Protocol p) const noexcept { return mean[static_cast<int>(p)]; }
  // the means over per_task (0 when there are none)
  void average() {
    for (int p = 0; p < 3; ++p) {
      double s = 0;
      for (const auto& ts : per_task) s += ts.by_protocol[p];
      mean[p] =
          per_task.empty() ? 0.0f : static_cast<float>(s / static_cast<double>(per_task.size()));
    }
  }
};

inline std::string jsonl_line(int iteration, int task, eval::Protocol p, int run,
                              const eval::RunResult& r) {
  nlohmann::json j;
  j["iteration"] = iteration;
  j["task"] = task;
  j["protocol"] = eval::protocol_name(p);
  j["run"] = run;
  j["score"] = r.score();
  nlohmann::json eps = nlohmann::json::array();
  for (const auto& ep : r.episodes)
    eps.push_back({{"return", ep.ret}, {"length", ep.length}, {"z", ep.z}});
  j["episodes"] = std::move(eps);
  return j.dump() + "\n";
}

template <class Env>
std::string trajectory_line(const Env& env, int task, int random_steps, const eval::RunResult& r,
                            const eval::Trace& seen) {
  auto rows = [](const std::vector<float>& flat) {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i + Env::kObsDim <= flat.size(); i += Env::kObsDim)
      out.push_back(
          std::vector<float>(flat.begin() + static_cast<std::ptrdiff_t>(i),
                             flat.begin() + static_cast<std::ptrdiff_t>(i + Env::kObsDim)));
    return out;
  };
  const std::span<const float> params = env.task_params(task);
  nlohmann::json j;
  j["task"] = task;
  j["task_params"] = std::vector<float>(params.begin(), params.end());
  j["random_steps"] = random_steps;
  j["random_context"] = rows(seen.random_obs);
  j["policy_context"] = rows(seen.policy_obs);
  j["trajectory"] = rows(seen.eval_obs);
  j["return"] = r.score();
  j["z"] = r.episodes.empty() ? std::vector<float>{} : r.episodes.back().z;
  return j.dump() + "\n";
}

// The protocols on every test task after `iteration`. Env is the robot the learner acts on: the
// one it trained on, or the same robot on another physics backend (same sizes), which then gets
// the same evaluation seeds.
template <class Env, class Learner>
EvalSummary meta_test(Learner& learner, ThreadPool& pool, const config::Config& cfg,
                      const TaskSplit& split, const TaskData& data, int iteration) {
  EvalSummary out;
  Env env(collect::task_family(cfg.env));  // the same task family the datasets were collected on
  eval::Evaluator<Env, Learner> ev(learner, pool, Learner::Dims::kNextObs);
  const eval::Schedule sched{cfg.algo.num_steps_per_eval, cfg.algo.num_exp_traj_eval,
                             cfg.algo.np_random_steps};
  // the final evaluation keeps what np_online saw, for the context/trajectory plots
  const bool trace = iteration + 1 == cfg.algo.num_iterations;
  eval::Trace seen;
  eval::LatentProbe<Learner> probe(
      learner, pool, std::min(cfg.algo.num_steps_per_eval, Learner::Dims::kMaxEvalContext),
      Learner::Dims::kNextObs);
  for (std::size_t i = 0; i < split.eval.size(); ++i) {
    TaskScores ts;
    ts.task = split.eval[i];
    for (eval::Protocol p : eval::kProtocols) {
      double sum = 0;
      for (int run = 0; run < cfg.algo.num_evals; ++run) {
        const std::uint64_t index =
            (static_cast<std::uint64_t>(iteration) * 4096 + static_cast<std::uint64_t>(ts.task)) *
                64 +
            static_cast<std::uint64_t>(run);
        Rng rng(static_cast<std::uint64_t>(cfg.util.seed),
                fmt::format("eval.{}", eval::protocol_name(p)), index);
        const bool traced = trace && p == eval::Protocol::np_online && run == 0;
        const eval::RunResult r =
            ev.run(env, ts.task, p, sched, rng, data.eval[i].get(), traced ? &seen : nullptr);
        sum += r.score();
        out.jsonl += jsonl_line(iteration, ts.task, p, run, r);
        if (traced) out.trajectories += trajectory_line(env, ts.task, sched.random_steps, r, seen);
      }
      ts.by_protocol[static_cast<int>(p)] = static_cast<float>(sum / cfg.algo.num_evals);
    }
    out.per_task.push_back(ts);
    if (trace) {
      Rng rng(static_cast<std::uint64_t>(cfg.util.seed), "eval.latents",
              static_cast<std::uint64_t>(iteration) * 4096 + static_cast<std::uint64_t>(ts.task));
      out.latents += probe.lines(*data.eval[i], iteration, ts.task, rng);
    }
  }
  out.average();
  return out;
}

}  // namespace csro::pipeline
