// One full CSRO gradient step at the point robot's paper shapes (T = 16 tasks, N = 1024 context
// rows, B = 256, latent 20: configs/point_robot.toml), with 1 and 2 threads: the figures
// csro_step_point_t{1,2}_us and _gflops, and issue 20's target (>= 70% of the 2-thread FMA peak);
// the same at configs/point_robot_medium.toml's N = 128, B = 64 (csro_step_point_medium_*).
//
// FLOPs count the dense products of the step as the learner runs them (learners/csro/): encoder and
// CLUB net over T*N rows, policy, twin Q (twice: data and new actions), V and target V over T*B
// rows, each forward 2*rows*sum(w_l*w_{l+1}), each weight gradient the same, each data gradient
// the same except that the first layer's data gradient is skipped where the input needs none.
// Element-wise work (activations, losses, Adam) is not counted: it is a few percent.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/config/config.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/learners/csro/csro_learner.hpp"
#include "engine/rl/sac_behavior.hpp"
#include "envs/point_robot/point_robot.hpp"
#include "perf/bench.hpp"

namespace csro::perf {
namespace {

using PointDims = learners::Dims<2, 2, 20, false, 16, 1024, 256>;  // as learners::DimsOf has it
using PointTrainer = learners::CsroLearner<PointDims>;

template <class Net>
constexpr double forward_flops_of(int rows) {
  double macs = 0.0;
  for (int l = 0; l < Net::kLayers; ++l)
    macs += static_cast<double>(Net::kWidths[static_cast<std::size_t>(l)]) *
            Net::kWidths[static_cast<std::size_t>(l) + 1];
  return 2.0 * macs * rows;
}
template <class Net>
constexpr double first_layer_flops(int rows) {
  return 2.0 * Net::kWidths[0] * Net::kWidths[1] * static_cast<double>(rows);
}
// forward + weight gradients + data gradients below the first layer
template <class Net>
constexpr double train_flops(int rows) {
  return 3.0 * forward_flops_of<Net>(rows) - first_layer_flops<Net>(rows);
}

double csro_step_flops(int T, int N, int B) {
  using Encoder = PointTrainer::Encoder::Net;
  using ClubNet = learners::Club<PointDims>::Net;
  using Sac = learners::ActorCritic<PointDims>::Sac;
  const int ctx = T * N, rl = T * B;
  double f = train_flops<Encoder>(ctx);
  f += train_flops<ClubNet>(ctx) + forward_flops_of<ClubNet>(ctx);  // L_VD step, then L_minMI
  f += train_flops<Sac::Policy>(rl);
  // each Q: trained on the data actions, then forward + data gradient on the new actions
  f += 2.0 * (train_flops<Sac::QNet>(rl) + 2.0 * forward_flops_of<Sac::QNet>(rl));
  f += train_flops<Sac::VNet>(rl) + forward_flops_of<Sac::VNet>(rl);  // V and the target V
  return f;
}

}  // namespace

// 30 training tasks of random-action point-robot episodes (the step's cost does not depend on
// the data's values).
std::vector<std::unique_ptr<TaskBuffer>> random_point_data(int tasks, int episodes) {
  std::vector<std::unique_ptr<TaskBuffer>> out;
  envs::PointRobot env(40);
  for (int task = 0; task < tasks; ++task) {
    Rng rng(5, "perf.point_data", static_cast<std::uint64_t>(task));
    std::vector<float> obs, act, rew, next;
    std::vector<std::uint8_t> term, tout;
    std::vector<std::int32_t> step;
    env.set_task(task);
    for (int ep = 0; ep < episodes; ++ep) {
      auto o = env.reset({nullptr, nullptr});
      for (int t = 0; t < envs::PointRobot::kMaxSteps; ++t) {
        const envs::PointRobot::Act a(rng.uniform(-1, 1), rng.uniform(-1, 1));
        const auto r = env.step(a);
        obs.insert(obs.end(), o.data(), o.data() + 2);
        act.insert(act.end(), a.data(), a.data() + 2);
        rew.push_back(r.reward);
        next.insert(next.end(), r.obs.data(), r.obs.data() + 2);
        term.push_back(r.truncated);
        tout.push_back(r.truncated);
        step.push_back(0);
        o = r.obs;
      }
    }
    DatasetInfo info;
    info.env_name = "point_robot";
    info.task_index = task;
    info.obs_dim = 2;
    info.act_dim = 2;
    out.push_back(std::make_unique<TaskBuffer>(
        info, TransitionArrays{obs, act, rew, next, term, tout, step}, "perf"));
  }
  return out;
}

void bench_sac_update(Context& ctx);

namespace {

// One CSRO step at T = 16 tasks and the given N and B: figures <base>_t{1,2}_us and _gflops.
void bench_csro_step_at(Context& ctx, const std::string& base, int N, int B,
                        const std::vector<const TaskBuffer*>& train, const char* target_text) {
  config::Config cfg = config::defaults();
  cfg.env.name = "point_robot";
  cfg.algo.name = "csro";
  cfg.algo.use_brac = false;
  cfg.algo.use_club = true;
  cfg.algo.meta_batch = 16;
  cfg.algo.embedding_batch_size = N;
  cfg.algo.batch_size = B;
  cfg.algo.latent_size = 20;
  const double flops = csro_step_flops(16, N, B);
  ctx.figures.set(base + "_gflop", flops * 1e-9);
  for (int threads : {1, 2}) {
    const std::string key = base + "_t" + std::to_string(threads);
    if (!selected(ctx.opt, key)) continue;
    std::fprintf(stderr, "  %s\n", key.c_str());
    ThreadPool pool(threads);
    auto trainer = std::make_unique<PointTrainer>(cfg, 0);
    const Timing t = measure(ctx.opt, [&] {
      const learners::RlkitStats st = trainer->step(pool, train);
      keep(&st);
    });
    const double gflops = flops / (t.median_us * 1e3);
    ctx.figures.set(key + "_us", t.median_us);
    ctx.figures.set(key + "_gflops", gflops);
    const std::size_t row =
        ctx.net_table.row({key, fmt_num(t.median_us, 0), fmt_num(gflops, 1), "-", "-", "-", "-",
                           "-", threads == 2 ? target_text : ""});
    ctx.pending_pct.push_back(
        {key + "_gflops", kernels::active().variant, threads, &ctx.net_table, row, 3});
  }
}

}  // namespace

void bench_csro_step(Context& ctx) {
  const auto data = random_point_data(30, 100);
  std::vector<const TaskBuffer*> train;
  for (const auto& b : data) train.push_back(b.get());
  // the paper's shapes, and configs/point_robot_medium.toml's (N = 128, B = 64), whose small
  // per-net batches (T * B = 1024 RL rows) are where barriers cost the most
  bench_csro_step_at(ctx, "csro_step_point", 1024, 256, train, ">= 70% of 2t peak");
  bench_csro_step_at(ctx, "csro_step_point_medium", 128, 64, train, "");
  bench_sac_update(ctx);
}

// One behaviour-agent update at the paper's collection shapes (2x1024 actor and critics, batch
// 1024, the point robot's S = A = 2). Collection runs one agent per core, so the machine's
// collection rate is about cores x this figure.
void bench_sac_update(Context& ctx) {
  const std::string key = "sac_update_h1024_b1024_t1";
  if (!selected(ctx.opt, key)) return;
  std::fprintf(stderr, "  %s\n", key.c_str());
  config::CollectConfig c = config::defaults().collect;
  c.hidden_size = 1024;
  c.batch_size = 1024;
  using Agent = rl::SacAgent<2, 2, 1024>;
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
  std::int64_t step = 0;
  const Timing t = measure(ctx.opt, [&] {
    const rl::SacUpdateStats st = agent->update(step++);
    keep(&st);
  });
  const double flops = agent->update_flops(true);
  const double gflops = flops / (t.median_us * 1e3);
  ctx.figures.set(key + "_us", t.median_us);
  ctx.figures.set(key + "_gflops", gflops);
  ctx.figures.set("sac_update_h1024_b1024_gflop", flops * 1e-9);
  const std::size_t row = ctx.net_table.row(
      {key, fmt_num(t.median_us, 0), fmt_num(gflops, 1), "-", "-", "-", "-", "-", ""});
  ctx.pending_pct.push_back(
      {key + "_gflops", kernels::active().variant, 1, &ctx.net_table, row, 3});
}

// After finish_percentages: the 2-thread scaling of both shapes and issue 20's target on the
// paper-shape step (>= 70% of the 2-thread FMA peak).
void check_csro_step(Context& ctx) {
  for (const std::string base : {"csro_step_point", "csro_step_point_medium"})
    if (ctx.figures.has(base + "_t1_us") && ctx.figures.has(base + "_t2_us"))
      ctx.figures.set(base + "_scaling_x",
                      ctx.figures.get(base + "_t1_us") / ctx.figures.get(base + "_t2_us"));
  const std::string pct = "csro_step_point_t2_pct_peak";
  if (!ctx.figures.has(pct)) return;
  const double v = ctx.figures.get(pct);
  ctx.check_table.row({">= 70% of 2t FMA peak", "csro_step_point_t2", fmt_num(v, 1) + "%",
                       v >= 70.0 ? "yes" : "NO"});
}

}  // namespace csro::perf
