// The profiling counters' overhead (engine/core/profile.hpp): the same workloads with the
// counters off and on, in the same run, alternating (off, on) three times and keeping each side's
// best median, so a load change during the run moves both sides alike.
//
//   profile_<workload>_off_us, _on_us   median µs per call, counters off / on
//   profile_<workload>_overhead_pct     100 (on - off) / off
//   profile_<workload>_timed_calls      counter calls (every counter) per workload call
//   profile_<workload>_ns_per_call      (on - off) / timed calls: the cost of one timed call
//
// "Off" is what CSRO_PROFILE=0 does to a run: the thread is bound to no profile, so each timed
// call site costs one thread_local load and a branch. "On" binds the thread (and, through
// parallel_for, the pool's workers) to a Profile, as every `csro run` does by default. The switch
// is a run-time one, not a compile-time one, so both sides run the same binary in the same run
// (the baseline-in-the-same-run rule of this directory). What "off" still pays, the load and the
// branch per call site, is in both sides and so not in the ratio; it is a few instructions next
// to the clock reads (about 20 ns each) that "on" adds.
//
// Workloads, the quick point robot's (configs/point_robot_quick.toml), which has the smallest
// per-call work and so the largest relative overhead of the shipped configs:
//   csro_step_quick_t{1,2}  one CSRO gradient step, T = 16, N = 64, B = 32 (the train stage)
//   collect_step            one behaviour-agent env step: act + env.step + SAC update, 2x256
//                           nets, batch 128 (the collect stage, most of a quick run's wall time)
//   eval_episode            one meta-test episode of 20 steps: batch-1 act + env.step (the eval
//                           stage: the most timed calls per µs)
#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include "engine/config/config.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/task_buffer.hpp"
#include "engine/learners/csro/csro_learner.hpp"
#include "engine/rl/sac_behavior.hpp"
#include "envs/point_robot/point_robot.hpp"
#include "perf/bench.hpp"

namespace csro::perf {
namespace {

using PointDims = learners::Dims<2, 2, 20, false, 16, 1024, 256>;  // as learners::DimsOf has it
using PointTrainer = learners::CsroLearner<PointDims>;

// fn with the counters off, then on, three times; the figures and a table row
template <class F>
void on_off(Context& ctx, const std::string& workload, F&& fn) {
  const std::string key = "profile_" + workload;
  if (!selected(ctx.opt, key)) return;
  std::fprintf(stderr, "  %s\n", key.c_str());
  profile::Profile prof(true, 16);
  std::int64_t on_calls = 0;
  double off = std::numeric_limits<double>::infinity(), on = off;
  for (int round = 0; round < 3; ++round) {
    off = std::min(off, measure(ctx.opt, fn).median_us);
    const profile::Bind bound(prof);
    on = std::min(on, measure(ctx.opt, [&] {
                        fn();
                        ++on_calls;
                      }).median_us);
  }
  const profile::Snapshot s = prof.snapshot();
  std::uint64_t timed = 0;
  for (const profile::Tally& t : s.tally) timed += t.calls;
  const double per_call = on_calls > 0 ? static_cast<double>(timed) / on_calls : 0.0;
  const double pct = 100.0 * (on - off) / off;
  const double ns = per_call > 0 ? (on - off) * 1e3 / per_call : 0.0;
  ctx.figures.set(key + "_off_us", off);
  ctx.figures.set(key + "_on_us", on);
  ctx.figures.set(key + "_overhead_pct", pct);
  ctx.figures.set(key + "_timed_calls", per_call);
  ctx.figures.set(key + "_ns_per_call", ns);
  ctx.profile_table.row({workload, fmt_num(off, 2), fmt_num(on, 2), fmt_num(pct, 2),
                         fmt_num(per_call, 1), fmt_num(ns, 1)});
  ctx.check_table.row(
      {"counters < 1% overhead", key, fmt_num(pct, 2) + "%", pct < 1.0 ? "yes" : "NO"});
}

void csro_step_quick(Context& ctx) {
  config::Config cfg = config::defaults();
  cfg.env.name = "point_robot";
  cfg.algo.name = "csro";
  cfg.algo.use_brac = false;
  cfg.algo.use_club = true;
  cfg.algo.meta_batch = 16;
  cfg.algo.embedding_batch_size = 64;
  cfg.algo.batch_size = 32;
  cfg.algo.latent_size = 20;
  const auto data = random_point_data(30, 20);
  std::vector<const TaskBuffer*> train;
  for (const auto& b : data) train.push_back(b.get());
  for (int threads : {1, 2}) {
    ThreadPool pool(threads);
    auto trainer = std::make_unique<PointTrainer>(cfg, 0);
    on_off(ctx, "csro_step_quick_t" + std::to_string(threads), [&] {
      const learners::RlkitStats st = trainer->step(pool, train);
      keep(&st);
    });
  }
}

void collect_step(Context& ctx) {
  config::CollectConfig c = config::defaults().collect;
  c.hidden_size = 256;
  c.batch_size = 128;
  using Agent = rl::SacAgent<2, 2, 256>;
  auto agent = std::make_unique<Agent>(c, 0, 0);
  rl::SacBatch& b = agent->batch();
  Rng rng(3, "perf.sac_batch", 0);
  for (int r = 0; r < b.rows; ++r) {
    for (int i = 0; i < 2; ++i) {
      b.obs[r * 2 + i] = rng.uniform(-1, 1);
      b.act[r * 2 + i] = rng.uniform(-1, 1);
      b.next_obs[r * 2 + i] = rng.uniform(-1, 1);
    }
    b.reward[r] = rng.uniform(-2, 0);
    b.not_done[r] = 1.0f;
  }
  envs::PointRobot env(40);
  env.set_task(0);
  envs::PointRobot::Obs obs = env.reset({nullptr, nullptr});
  std::int64_t step = 0;
  on_off(ctx, "collect_step", [&] {
    // as collect/task_schedule.hpp times it: the env step is a counter of its own
    const envs::PointRobot::Act a = agent->act(obs, true, rng);
    const auto r = profile::timed(profile::Counter::env_step, [&] { return env.step(a); });
    obs = r.truncated ? env.reset({nullptr, nullptr}) : r.obs;
    const rl::SacUpdateStats st = agent->update(step++);
    keep(&st);
  });
}

void eval_episode(Context& ctx) {
  config::Config cfg = config::defaults();
  cfg.env.name = "point_robot";
  cfg.algo.name = "csro";
  cfg.algo.use_brac = false;
  cfg.algo.meta_batch = 16;
  cfg.algo.embedding_batch_size = 64;
  cfg.algo.batch_size = 32;
  cfg.algo.latent_size = 20;
  auto learner = std::make_unique<PointTrainer>(cfg, 0);
  ThreadPool pool(1);
  envs::PointRobot env(40);
  env.set_task(3);
  Rng rng(4, "perf.eval", 0);
  float z[20];
  for (float& v : z) v = rng.uniform(-1, 1);
  on_off(ctx, "eval_episode", [&] {
    // as eval/protocols.hpp runs a deterministic episode
    auto obs = env.reset({nullptr, nullptr});
    float ret = 0;
    for (int t = 0; t < envs::PointRobot::kMaxSteps; ++t) {
      envs::PointRobot::Act a;
      learner->act(pool, obs.data(), z, true, rng, a.data());
      const auto r = profile::timed(profile::Counter::env_step, [&] { return env.step(a); });
      ret += r.reward;
      obs = r.obs;
    }
    keep(&ret);
  });
}

}  // namespace

void bench_profile(Context& ctx) {
  csro_step_quick(ctx);
  collect_step(ctx);
  eval_episode(ctx);
}

}  // namespace csro::perf
