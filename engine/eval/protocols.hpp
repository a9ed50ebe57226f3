// The three meta-test protocols of ../shared/spec/csro-algorithm.md section 5, on one test task.
//
//   prior     (Average_OnlineReturn):   deterministic episodes; z = 0 for the first K episodes,
//                                       then z from every transition seen so far (5.2)
//   offline   (Average_OfflineReturn):  before each episode, P more transitions from the test
//                                       task's offline dataset join the context (5.3)
//   np_online (Average_NpOnlineReturn): CSRO's non-prior collection: exploration chunks whose
//                                       first t_r steps (counted the reference's way) take
//                                       uniform actions, then the policy with the latest z;
//                                       scored on deterministic evaluation episodes (5.4)
//
// Every run ends with the return of its last evaluation episode, the reference's logged score.
// Each run draws from its own RNG stream keyed by (seed, protocol, run index), so an evaluation
// is the same whether or not training was interrupted and resumed before it.
// Deviation, written down: the reference samples a policy action even on the uniform steps and
// throws it away; we do not compute it (it changes no result, only RNG consumption).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "engine/core/profile.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"
#include "envs/env.hpp"

namespace csro::eval {

enum class Protocol : std::uint8_t { prior = 0, offline = 1, np_online = 2 };
inline constexpr Protocol kProtocols[] = {Protocol::np_online, Protocol::offline, Protocol::prior};

constexpr std::string_view protocol_name(Protocol p) {
  switch (p) {
    case Protocol::prior:
      return "prior";
    case Protocol::offline:
      return "offline";
    case Protocol::np_online:
      return "np_online";
  }
  return "?";
}

struct Schedule {
  int steps_per_eval = 400;  // E
  int exp_traj = 1;          // K: z is first inferred after K * P steps
  int random_steps = 200;    // t_r
};

struct Episode {
  float ret = 0;
  int length = 0;
  std::vector<float> z;  // the z the episode was played with
};

// What a traced run saw, for plots (the seed's Figure 8): the next-observations of the context
// transitions taken with uniform actions and with the policy, and the observations of the last
// scored episode (its reset observation first). Rows of E::kObsDim floats.
struct Trace {
  std::vector<float> random_obs, policy_obs, eval_obs;
};

struct RunResult {
  std::vector<Episode> episodes;  // the evaluation (scored) episodes, in order
  float score() const { return episodes.empty() ? 0.0f : episodes.back().ret; }
};

namespace detail {
inline float uniform01(void* rng) {
  return static_cast<Rng*>(rng)->uniform();
}
}  // namespace detail

// Agent: a learner's meta-test face (prior_z, infer_z, act; learners/learner.hpp); E: the
// environment type.
template <class E, class Agent>
class Evaluator {
 public:
  static constexpr int S = E::kObsDim, A = E::kActDim;
  static constexpr int L = Agent::Dims::L, C = Agent::Dims::C;
  static constexpr int kMaxContext = 2048;  // rows kept; the oldest are dropped beyond it

  Evaluator(Agent& agent, ThreadPool& pool, bool next_obs_in_context)
      : agent_(agent),
        pool_(pool),
        next_obs_(next_obs_in_context),
        context_(static_cast<std::size_t>(kMaxContext) * C) {}

  // trace: where to record what the run saw (nullptr: nothing is recorded)
  RunResult run(E& env, int task, Protocol protocol, const Schedule& sched, Rng& rng,
                const TaskBuffer* offline_data, Trace* trace = nullptr) {
    trace_ = trace;
    if (trace_) *trace_ = {};
    env.set_task(task);
    rows_ = 0;
    agent_.prior_z(rng, z_);
    switch (protocol) {
      case Protocol::prior:
        return prior(env, sched, rng);
      case Protocol::offline:
        return offline(env, sched, rng, *offline_data);
      case Protocol::np_online:
        return np_online(env, sched, rng);
    }
    return {};
  }

 private:
  // 5.2: every transition joins the context; z refreshed after each episode once K*P steps passed
  RunResult prior(E& env, const Schedule& sched, Rng& rng) {
    RunResult out;
    int steps = 0;
    while (steps < sched.steps_per_eval) {
      const Episode ep =
          episode(env, rng, /*deterministic=*/true, E::kMaxSteps, /*record=*/true, -1, 0);
      steps += ep.length;
      out.episodes.push_back(ep);
      if (steps >= sched.exp_traj * E::kMaxSteps) infer(rng);
    }
    return out;
  }

  // 5.3: P offline transitions join the context before each episode; the episode does not
  RunResult offline(E& env, const Schedule& sched, Rng& rng, const TaskBuffer& data) {
    RunResult out;
    int steps = 0;
    std::vector<float> obs(static_cast<std::size_t>(E::kMaxSteps) * S),
        act(static_cast<std::size_t>(E::kMaxSteps) * A), rew(E::kMaxSteps),
        next(static_cast<std::size_t>(E::kMaxSteps) * S), done(E::kMaxSteps);
    while (steps < sched.steps_per_eval) {
      data.sample(rng, E::kMaxSteps,
                  BatchOut{obs.data(), act.data(), rew.data(), next.data(), done.data(), nullptr});
      for (int i = 0; i < E::kMaxSteps; ++i)
        push_row(&obs[static_cast<std::size_t>(i) * S], &act[static_cast<std::size_t>(i) * A],
                 rew[static_cast<std::size_t>(i)], &next[static_cast<std::size_t>(i) * S]);
      infer(rng);
      const Episode ep = episode(env, rng, true, E::kMaxSteps, false, -1, 0);
      steps += ep.length;
      out.episodes.push_back(ep);
    }
    return out;
  }

  // 5.4: exploration chunk (>= P steps, uniform while n_eval + i < t_r), then one scored
  // deterministic episode capped at E - n_eval steps, then z from the exploration context once
  // n_eval >= K*P
  RunResult np_online(E& env, const Schedule& sched, Rng& rng) {
    RunResult out;
    int n_eval = 0;
    while (n_eval < sched.steps_per_eval) {
      int chunk = 0;
      while (chunk < E::kMaxSteps) {
        const Episode ep = episode(env, rng, false, E::kMaxSteps, true, sched.random_steps, n_eval);
        chunk += ep.length;
      }
      const int cap = std::min(E::kMaxSteps, sched.steps_per_eval - n_eval);
      const Episode ep = episode(env, rng, true, cap, false, -1, 0);
      n_eval += ep.length;
      out.episodes.push_back(ep);
      if (n_eval >= sched.exp_traj * E::kMaxSteps) infer(rng);
    }
    return out;
  }

  // One episode of at most max_steps. Step i takes a uniform action when
  // counter_base + i < random_until; otherwise the policy (deterministic or sampled) with z.
  Episode episode(E& env, Rng& rng, bool deterministic, int max_steps, bool record,
                  int random_until, int counter_base) {
    Episode ep;
    ep.z.assign(z_, z_ + L);
    envs::UniformSource noise{&rng, detail::uniform01};
    typename E::Obs obs = env.reset(noise);
    if (trace_ && !record) trace_->eval_obs.assign(obs.data(), obs.data() + S);
    typename E::Act a;
    for (int i = 0; i < max_steps; ++i) {
      const bool uniform = counter_base + i < random_until;
      if (uniform) {
        for (int d = 0; d < A; ++d) a[d] = rng.uniform(-1.0f, 1.0f);
      } else {
        agent_.act(pool_, obs.data(), z_, deterministic, rng, a.data());
      }
      const auto r = profile::timed(profile::Counter::env_step, [&] { return env.step(a); });
      if (trace_) {
        std::vector<float>& rows = !record   ? trace_->eval_obs
                                   : uniform ? trace_->random_obs
                                             : trace_->policy_obs;
        rows.insert(rows.end(), r.obs.data(), r.obs.data() + S);
      }
      ep.ret += r.reward;
      ++ep.length;
      if (record) push_row(obs.data(), a.data(), r.reward, r.obs.data());
      obs = r.obs;
      if (r.terminated || r.truncated) break;
    }
    return ep;
  }

  void push_row(const float* s, const float* a, float r, const float* s_next) {
    if (rows_ == kMaxContext) {  // keep the newest rows
      std::memmove(context_.data(), context_.data() + C,
                   sizeof(float) * static_cast<std::size_t>(kMaxContext - 1) * C);
      --rows_;
    }
    float* row = context_.data() + static_cast<std::size_t>(rows_) * C;
    std::memcpy(row, s, sizeof(float) * S);
    std::memcpy(row + S, a, sizeof(float) * A);
    row[S + A] = r;
    if (next_obs_) std::memcpy(row + S + A + 1, s_next, sizeof(float) * S);
    ++rows_;
  }

  void infer(Rng& rng) { agent_.infer_z(pool_, context_.data(), rows_, rng, z_); }

  Agent& agent_;
  ThreadPool& pool_;
  Trace* trace_ = nullptr;
  bool next_obs_;
  std::vector<float> context_;
  int rows_ = 0;
  float z_[L] = {};
};

}  // namespace csro::eval
