// Environment steps per second on one core, for every registered env x backend, beside the raw
// engine step rate of the same world where the env exposes its robot (the planar robots on Box2D
// and ODE). An env step is what collection pays: denormalised random action, torques every
// sub-step, the control period's sub-steps, observation, reward and termination, and a reset when
// the episode ends. The raw figure times the physics alone on that world (hinge torques and the
// engine's step, the same actions, episodes of the env's mean length) and counts engine steps, so
// env / (raw / substeps) is what the wrapper around the engine costs. Where the MuJoCo reference
// backend ran in the same invocation, a second table gives each env's rate as a ratio to MuJoCo's
// on the same robot, against issue 20's targets.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/rng.hpp"
#include "envs/registry.hpp"
#include "perf/bench.hpp"

namespace csro::perf {
namespace {

// the targets of the issues: cheetah on Box2D >= 25k, ant on ODE >= 6k env steps/s on one core
double target_of(std::string_view name, std::string_view backend) {
  if (name == "cheetah_vel" && backend == "box2d") return 25'000.0;
  if (name == "ant_goal" && backend == "ode") return 6'000.0;
  return 0.0;
}

// issue 20: every re-implemented env >= 1.5x MuJoCo's env steps/s, the Box2D cheetah >= 2x
double mujoco_ratio_target(std::string_view name, std::string_view backend) {
  return name == "cheetah_vel" && backend == "box2d" ? 2.0 : 1.5;
}

struct EnvRate {
  std::string name, backend;
  double rate = 0.0;
};

template <class E>
void bench_env(Context& ctx, Table& table, std::vector<EnvRate>& rates) {
  const std::string env_key = "env_" + std::string(E::kName) + "_" + std::string(E::kBackend);
  const std::string raw_key = std::string(E::kBackend) + "_raw_" + std::string(E::kName);
  const double target = target_of(E::kName, E::kBackend);
  constexpr bool kHasRobot = requires(E & e) {
    e.robot().substeps();
  };
  if (!selected(ctx.opt, env_key) && !selected(ctx.opt, raw_key)) return;
  std::fprintf(stderr, "  %s\n", env_key.c_str());

  E env(envs::TaskFamily{});
  Rng rng(7, "perf.envs", 0);
  const envs::UniformSource noise{&rng, uniform01};
  // a fixed table of random actions keeps the generator out of the timed loop
  std::vector<typename E::Act> actions(4096);
  for (auto& a : actions)
    for (int i = 0; i < E::kActDim; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
  std::size_t next = 0;
  int task = 0;
  auto new_episode = [&] {
    task = (task + 1) % env.task_count();
    env.set_task(task);
    env.reset(noise);
  };
  new_episode();

  double env_rate = 0.0, raw_rate = 0.0;
  std::int64_t calls = 0, episodes = 0;
  if (selected(ctx.opt, env_key)) {
    const Timing t = measure(ctx.opt, [&] {
      const auto r = env.step(actions[next++ % actions.size()]);
      keep(&r);
      ++calls;
      if (r.terminated || r.truncated) {
        ++episodes;
        new_episode();
      }
    });
    env_rate = 1e6 / t.median_us;
    rates.push_back({std::string(E::kName), std::string(E::kBackend), env_rate});
    ctx.figures.set(env_key + "_us", t.median_us);
    ctx.figures.set(env_key + "_steps_per_s", env_rate);
  }

  int substeps = 0;
  if constexpr (kHasRobot) substeps = env.robot().substeps();
  if constexpr (kHasRobot)
    if (selected(ctx.opt, raw_key)) {
      // the physics alone: PlanarRobot::step (the hinge torques and b2World::Step) on the same
      // actions, in episodes as long as the env's were on average (the hopper falls early)
      const std::int64_t length =
          episodes > 0 ? std::max<std::int64_t>(1, calls / episodes) : E::kMaxSteps;
      auto& physics = env.robot();
      std::int64_t in_episode = 0;
      new_episode();
      const Timing t = measure(ctx.opt, [&] {
        const auto& a = actions[next++ % actions.size()];
        std::array<float, E::kActDim> ctrl{};
        for (int i = 0; i < E::kActDim; ++i)
          ctrl[static_cast<std::size_t>(i)] = envs::denormalize_action(a[i], -1.0f, 1.0f);
        physics.step(ctrl);
        if (++in_episode == length) {
          in_episode = 0;
          new_episode();
        }
      });
      raw_rate = substeps * 1e6 / t.median_us;
      ctx.figures.set(raw_key + "_steps_per_s", raw_rate);
      ctx.figures.set(raw_key + "_substep_us", t.median_us / substeps);
    }

  const double ceiling =
      substeps > 0 ? raw_rate / substeps : 0.0;  // env steps/s if stepping the engine were all
  if (env_rate > 0.0 && raw_rate > 0.0)
    ctx.figures.set(env_key + "_of_raw_pct", 100.0 * env_rate / ceiling);
  const bool has_target = target > 0.0 && env_rate > 0.0;
  table.row({env_key, env_rate > 0.0 ? fmt_num(env_rate, 0) : "-",
             raw_rate > 0.0 ? fmt_num(raw_rate, 0) : "-",
             substeps > 0 ? std::to_string(substeps) : "-",
             raw_rate > 0.0 ? fmt_num(ceiling, 0) : "-",
             env_rate > 0.0 && raw_rate > 0.0 ? fmt_num(100.0 * env_rate / ceiling, 1) : "-",
             has_target ? ">= " + fmt_num(target, 0) : "-",
             has_target ? (env_rate >= target ? "yes" : "NO") : "-"});
  if (has_target)
    ctx.check_table.row({">= " + fmt_num(target, 0) + " env steps/s (1 core)",
                         env_key + "_steps_per_s", fmt_num(env_rate, 0),
                         env_rate >= target ? "yes" : "NO"});
}

}  // namespace

void bench_envs(Context& ctx) {
  Table table({"env", "env steps/s", "raw engine steps/s", "substeps", "raw / substeps",
               "env % of raw", "target", "met"});
  std::vector<EnvRate> rates;
  [&]<class... E>(envs::TypeList<E...>) {
    (([&] {
       if constexpr (!std::is_same_v<E, envs::PointRobot>) bench_env<E>(ctx, table, rates);
     }()),
     ...);
  }(envs::EnvList{});
  if (!table.empty())
    std::printf("%s(one core; random actions, reset when an episode ends)\n\n",
                (ctx.opt.markdown ? table.markdown() : table.str()).c_str());

  // each env against MuJoCo on the same robot, measured above in this run
  Table vs({"env", "env steps/s", "mujoco steps/s", "env / mujoco", "target", "met"});
  for (const EnvRate& r : rates) {
    if (r.backend == "mujoco") continue;
    const auto ref = std::find_if(rates.begin(), rates.end(), [&](const EnvRate& m) {
      return m.backend == "mujoco" && m.name == r.name;
    });
    if (ref == rates.end() || ref->rate <= 0.0) continue;
    const double ratio = r.rate / ref->rate, target = mujoco_ratio_target(r.name, r.backend);
    const std::string key = "env_" + r.name + "_" + r.backend + "_vs_mujoco";
    const std::string met = ratio >= target ? "yes" : "NO";
    ctx.figures.set(key, ratio);
    vs.row({"env_" + r.name + "_" + r.backend, fmt_num(r.rate, 0), fmt_num(ref->rate, 0),
            fmt_num(ratio, 2) + "x", ">= " + fmt_num(target, 1) + "x", met});
    ctx.check_table.row(
        {">= " + fmt_num(target, 1) + "x MuJoCo's env steps/s", key, fmt_num(ratio, 2), met});
  }
  if (!vs.empty())
    std::printf("%s(the same run; issue 20's targets)\n\n",
                (ctx.opt.markdown ? vs.markdown() : vs.str()).c_str());
}

}  // namespace csro::perf
