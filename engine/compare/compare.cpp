#include "engine/compare/compare.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/rng.hpp"
#include "engine/report/gnuplot.hpp"

namespace csro::compare {
namespace {

float draw_uniform(void* state) {
  return static_cast<Rng*>(state)->uniform();
}
// a reset with every uniform at 1/2: U(lo, hi) noise is then exactly its midpoint (0 for the
// symmetric resets of spec 2), so the pose is qpos0; the velocities are zeroed after it
float half(void*) {
  return 0.5f;
}

// a free root joint has a quaternion (4 qpos) for its 3 angular velocities; a planar root has none
bool free_root(std::size_t qpos_dim, std::size_t qvel_dim) {
  return qpos_dim == qvel_dim + 1;
}
int root_qpos(bool free) {
  return free ? 7 : 3;
}

struct Accum {
  std::vector<double> joint, pos, angle, vel;
  explicit Accum(int n) : joint(n), pos(n), angle(n), vel(n) {}
  void add(int t, const StateDistance& d) {
    const auto i = static_cast<std::size_t>(t);
    joint[i] += d.joint_rms;
    pos[i] += d.root_pos;
    angle[i] += d.root_angle;
    vel[i] += d.qvel_rms;
  }
  Divergence scaled(std::string a, std::string b, double k) const {
    Divergence d{std::move(a), std::move(b), joint, pos, angle, vel};
    for (auto* v : {&d.joint_rms, &d.root_pos, &d.root_angle, &d.qvel_rms})
      for (double& x : *v) x *= k;
    return d;
  }
};

struct States {
  std::vector<std::vector<float>> qpos, qvel;
};

// One open-loop sequence: every sim starts from sims[0]'s state, its reset drawn from reset_rng,
// or with none the rest state (qpos0, zero velocity); returns per step the states. actions(t, a)
// fills the action of step t.
template <class ActionFn>
std::vector<States> rollout(std::vector<std::unique_ptr<Sim>>& sims, int task, int horizon,
                            Rng* reset_rng, ActionFn&& actions) {
  const std::size_t n = sims.size();
  Sim& ref = *sims[0];
  std::vector<float> qpos(static_cast<std::size_t>(ref.qpos_dim())),
      qvel(static_cast<std::size_t>(ref.qvel_dim()));
  for (auto& s : sims) s->set_task(task);
  if (reset_rng == nullptr) {
    ref.reset(envs::UniformSource{nullptr, half});
    ref.get_state(qpos, qvel);
    std::fill(qvel.begin(), qvel.end(), 0.0f);
  } else {
    ref.reset(envs::UniformSource{reset_rng, draw_uniform});
    ref.get_state(qpos, qvel);
  }
  for (auto& s : sims) {
    s->reset(envs::UniformSource{nullptr, half});  // zero the step counter, then take the state
    s->set_state(qpos, qvel);
  }
  std::vector<States> out(static_cast<std::size_t>(horizon));
  std::vector<float> action(static_cast<std::size_t>(ref.act_dim()));
  for (int t = 0; t < horizon; ++t) {
    actions(t, action);
    States& st = out[static_cast<std::size_t>(t)];
    st.qpos.resize(n);
    st.qvel.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      sims[k]->step(action);
      st.qpos[k] = qpos;
      st.qvel[k] = qvel;
      sims[k]->get_state(st.qpos[k], st.qvel[k]);
    }
  }
  return out;
}

double episode_return(Sim& sim, int task, Rng& reset_rng,
                      const std::function<void(std::span<const float>, std::span<float>)>& act) {
  sim.set_task(task);
  sim.reset(envs::UniformSource{&reset_rng, draw_uniform});
  std::vector<float> action(static_cast<std::size_t>(sim.act_dim()));
  double ret = 0.0;
  for (int t = 0; t < sim.max_steps(); ++t) {
    act(sim.obs(), action);
    const StepOut r = sim.step(action);
    ret += static_cast<double>(r.reward);
    if (r.terminated || r.truncated) break;
  }
  return ret;
}

}  // namespace

StateDistance state_distance(std::span<const float> qpos_a, std::span<const float> qvel_a,
                             std::span<const float> qpos_b, std::span<const float> qvel_b) {
  const bool free = free_root(qpos_a.size(), qvel_a.size());
  const auto rq = static_cast<std::size_t>(root_qpos(free));
  StateDistance d{};
  double sq = 0.0;
  for (std::size_t i = rq; i < qpos_a.size(); ++i)
    sq += std::pow(static_cast<double>(qpos_a[i]) - qpos_b[i], 2);
  d.joint_rms = qpos_a.size() > rq ? std::sqrt(sq / static_cast<double>(qpos_a.size() - rq)) : 0.0;
  if (free) {
    d.root_pos =
        std::sqrt(std::pow(qpos_a[0] - qpos_b[0], 2.0) + std::pow(qpos_a[1] - qpos_b[1], 2.0) +
                  std::pow(qpos_a[2] - qpos_b[2], 2.0));
    double dot = 0.0, na = 0.0, nb = 0.0;
    for (std::size_t i = 3; i < 7; ++i) {
      dot += static_cast<double>(qpos_a[i]) * qpos_b[i];
      na += static_cast<double>(qpos_a[i]) * qpos_a[i];
      nb += static_cast<double>(qpos_b[i]) * qpos_b[i];
    }
    // the rotation angle between the two orientations (q and -q are one rotation)
    d.root_angle = 2.0 * std::acos(std::min(1.0, std::abs(dot) / std::sqrt(na * nb)));
  } else {
    d.root_pos = std::hypot(static_cast<double>(qpos_a[0]) - qpos_b[0],
                            static_cast<double>(qpos_a[1]) - qpos_b[1]);
    d.root_angle = std::abs(static_cast<double>(qpos_a[2]) - qpos_b[2]);
  }
  sq = 0.0;
  for (std::size_t i = 0; i < qvel_a.size(); ++i)
    sq += std::pow(static_cast<double>(qvel_a[i]) - qvel_b[i], 2);
  d.qvel_rms = std::sqrt(sq / static_cast<double>(qvel_a.size()));
  return d;
}

Result run(const std::string& env, std::vector<std::unique_ptr<Sim>>& sims, const Options& opt,
           const std::function<Policy(int task)>* trained) {
  CSRO_ASSERT(sims.size() >= 2);
  Result r;
  r.env = env;
  for (const auto& s : sims) r.backends.emplace_back(s->backend());
  const int horizon =
      opt.horizon > 0 ? std::min(opt.horizon, sims[0]->max_steps()) : sims[0]->max_steps();
  r.horizon = horizon;
  r.sequences = opt.sequences;
  r.tasks = opt.tasks;
  const std::size_t n = sims.size();
  const bool free = free_root(static_cast<std::size_t>(sims[0]->qpos_dim()),
                              static_cast<std::size_t>(sims[0]->qvel_dim()));
  const int height_index = free ? 2 : 1;  // torso z (free joint) or rootz (planar)

  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) pairs.emplace_back(a, b);

  auto distances = [&](const std::vector<States>& states, std::vector<Accum>& acc) {
    for (int t = 0; t < horizon; ++t) {
      const States& st = states[static_cast<std::size_t>(t)];
      for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto [a, b] = pairs[p];
        acc[p].add(t, state_distance(st.qpos[a], st.qvel[a], st.qpos[b], st.qvel[b]));
      }
    }
  };

  // (a) the reference trace: qpos0, zero velocity, zero action, on the first test task
  const int rest_task = opt.tasks.empty() ? 0 : opt.tasks.front();
  {
    const std::vector<States> states =
        rollout(sims, rest_task, horizon, nullptr,
                [](int, std::span<float> a) { std::fill(a.begin(), a.end(), 0.0f); });
    std::vector<Accum> acc(pairs.size(), Accum(horizon));
    distances(states, acc);
    for (std::size_t p = 0; p < pairs.size(); ++p)
      r.rest.push_back(acc[p].scaled(r.backends[pairs[p].first], r.backends[pairs[p].second], 1.0));
    r.rest_height.assign(n, std::vector<double>(static_cast<std::size_t>(horizon)));
    for (int t = 0; t < horizon; ++t)
      for (std::size_t k = 0; k < n; ++k)
        r.rest_height[k][static_cast<std::size_t>(t)] =
            states[static_cast<std::size_t>(t)].qpos[k][static_cast<std::size_t>(height_index)];
  }
  // (a) random resets and uniform random actions, averaged over the sequences
  if (opt.sequences > 0) {
    std::vector<Accum> acc(pairs.size(), Accum(horizon));
    for (int s = 0; s < opt.sequences; ++s) {
      const int task =
          opt.tasks.empty() ? 0 : opt.tasks[static_cast<std::size_t>(s) % opt.tasks.size()];
      Rng reset_rng(opt.seed, "compare.open_loop_reset", static_cast<std::uint64_t>(s));
      Rng action_rng(opt.seed, "compare.open_loop_actions", static_cast<std::uint64_t>(s));
      const std::vector<States> states =
          rollout(sims, task, horizon, &reset_rng, [&](int, std::span<float> a) {
            for (float& x : a) x = action_rng.uniform(-1.0f, 1.0f);
          });
      distances(states, acc);
    }
    for (std::size_t p = 0; p < pairs.size(); ++p)
      r.random.push_back(acc[p].scaled(r.backends[pairs[p].first], r.backends[pairs[p].second],
                                       1.0 / opt.sequences));
  }

  // (b) returns: the same reset noise and random actions on every backend
  auto measure = [&](Sim& sim, const std::string& policy_name, auto&& policy_for_task) {
    ReturnStats st;
    st.backend = std::string(sim.backend());
    st.policy = policy_name;
    std::vector<double> all;
    for (std::size_t ti = 0; ti < opt.tasks.size(); ++ti) {
      const int task = opt.tasks[ti];
      double sum = 0.0;
      for (int e = 0; e < opt.episodes; ++e) {
        const auto stream =
            static_cast<std::uint64_t>(task) * 100000u + static_cast<std::uint64_t>(e);
        Rng reset_rng(opt.seed, "compare.returns_reset", stream);
        Rng action_rng(opt.seed, "compare.returns_actions", stream);
        const double ret = episode_return(sim, task, reset_rng, policy_for_task(task, action_rng));
        sum += ret;
        all.push_back(ret);
      }
      st.per_task.push_back(opt.episodes > 0 ? sum / opt.episodes : 0.0);
    }
    st.episodes = static_cast<int>(all.size());
    if (!all.empty()) {
      for (double x : all) st.mean += x;
      st.mean /= static_cast<double>(all.size());
      double var = 0.0;
      for (double x : all) var += (x - st.mean) * (x - st.mean);
      st.std = all.size() > 1 ? std::sqrt(var / static_cast<double>(all.size() - 1)) : 0.0;
    }
    r.returns.push_back(std::move(st));
  };
  if (opt.episodes > 0)  // --episodes 0: no returns, rather than rows of zeros
    for (auto& sim : sims) {
      measure(*sim, "random", [](int, Rng& rng) -> Policy {
        return [&rng](std::span<const float>, std::span<float> a) {
          for (float& x : a) x = rng.uniform(-1.0f, 1.0f);
        };
      });
      if (trained != nullptr)
        measure(*sim, "trained", [&](int task, Rng&) -> Policy { return (*trained)(task); });
    }
  return r;
}

const TransferStats& Transfer::source() const {
  for (const TransferStats& s : per_backend)
    if (s.backend == trained_on) return s;
  return per_backend.front();  // not reached: the run's backend is always measured
}

nlohmann::json to_json(const Result& r) {
  auto div = [](const std::vector<Divergence>& v) {
    nlohmann::json out = nlohmann::json::array();
    for (const Divergence& d : v)
      out.push_back({{"a", d.a},
                     {"b", d.b},
                     {"joint_rms", d.joint_rms},
                     {"root_pos", d.root_pos},
                     {"root_angle", d.root_angle},
                     {"qvel_rms", d.qvel_rms}});
    return out;
  };
  nlohmann::json ret = nlohmann::json::array();
  for (const ReturnStats& s : r.returns)
    ret.push_back({{"backend", s.backend},
                   {"policy", s.policy},
                   {"mean", s.mean},
                   {"std", s.std},
                   {"episodes", s.episodes},
                   {"per_task", s.per_task}});
  nlohmann::json heights = nlohmann::json::object();
  for (std::size_t k = 0; k < r.backends.size(); ++k) heights[r.backends[k]] = r.rest_height[k];
  nlohmann::json out = {{"env", r.env},
                        {"backends", r.backends},
                        {"horizon", r.horizon},
                        {"sequences", r.sequences},
                        {"tasks", r.tasks},
                        {"rest", div(r.rest)},
                        {"random", div(r.random)},
                        {"rest_height", heights},
                        {"returns", ret}};
  if (r.transfer) {
    const Transfer& t = *r.transfer;
    nlohmann::json rows = nlohmann::json::array();
    for (const TransferStats& s : t.per_backend)
      rows.push_back({{"backend", s.backend},
                      {"np_online", s.np_online},
                      {"offline", s.offline},
                      {"prior", s.prior},
                      {"np_online_per_task", s.np_online_per_task}});
    out["transfer"] = {{"run_dir", t.run_dir},       {"algo", t.algo},   {"seed", t.seed},
                       {"trained_on", t.trained_on}, {"tasks", t.tasks}, {"per_backend", rows}};
  }
  return out;
}

report::ReportFiles to_report(const Result& r) {
  using report::Blocks;
  using report::Range;
  report::ReportFiles files;
  const std::string stem_base = report::file_safe(r.env);
  static constexpr const char* kMetric[] = {"joint angles, RMS over hinges (rad)",
                                            "root position (m)", "root orientation (rad)",
                                            "velocities, RMS over qvel"};
  auto field = [](const Divergence& d, int m) -> const std::vector<double>& {
    return m == 0 ? d.joint_rms : m == 1 ? d.root_pos : m == 2 ? d.root_angle : d.qvel_rms;
  };

  // divergence figure: 2 rows (reference trace, random) x 4 metrics, one line per pair, log y
  auto divergence_figure = [&](const std::vector<Divergence>& v, const std::string& which,
                               const std::string& title) {
    report::Figure f;
    f.stem = stem_base + "_divergence_" + which;
    Blocks data;
    Range x{0.5, static_cast<double>(r.horizon) + 0.5};
    std::vector<std::array<int, 4>> index(v.size());
    std::array<Range, 4> y;
    for (std::size_t p = 0; p < v.size(); ++p)
      for (int m = 0; m < 4; ++m) {
        std::string rows = "# step distance\n";
        const auto& vals = field(v[p], m);
        for (std::size_t t = 0; t < vals.size(); ++t) {
          const double val = std::max(vals[t], 1e-9);  // log axis
          rows += fmt::format("{} {}\n", t + 1, report::num(val));
          y[static_cast<std::size_t>(m)].add(val);
        }
        index[p][static_cast<std::size_t>(m)] =
            data.add(fmt::format("{} vs {} / {}", v[p].a, v[p].b, kMetric[m]), rows);
      }
    f.data = std::move(data.text);
    std::string s = report::header(f.stem, r.env + ": " + title, 1500, 420);
    s +=
        fmt::format("set multiplot layout 1,4 title {}\n", report::gp_quoted(r.env + ": " + title));
    s += "set grid\nset logscale y\nset key below horizontal\nset xlabel \"env step\"\n";
    s += fmt::format("set xrange {}\n", x.gp());
    for (int m = 0; m < 4; ++m) {
      const Range& yr = y[static_cast<std::size_t>(m)];
      const double lo = std::max(yr.lo, 1e-9), hi = std::max(yr.hi, lo * 10);
      s += fmt::format("set title {}\nset yrange [{}:{}]\n", report::gp_quoted(kMetric[m]),
                       report::num(lo / 2), report::num(hi * 2));
      std::vector<std::string> el;
      for (std::size_t p = 0; p < v.size(); ++p)
        el.push_back(fmt::format("'{}.dat' index {} using 1:2 with lines lw 2 lc rgb '{}' title {}",
                                 f.stem, index[p][static_cast<std::size_t>(m)], report::colour(p),
                                 report::gp_quoted(v[p].a + " vs " + v[p].b)));
      s += report::plot(el);
    }
    s += "unset multiplot\n";
    f.script = std::move(s);
    return f;
  };

  std::string& md = files.markdown;
  md += fmt::format(
      "# Cross-simulator comparison: {}\n\nMade by `csro compare` on the backends {}. "
      "Every backend starts each sequence from the same generalized state (the first backend's "
      "reset, "
      "copied with set_state) and gets the same actions; the distances are between each pair's "
      "MuJoCo "
      "generalized coordinates after every env step. Horizon {} env steps; {} random "
      "sequences.\n\n",
      r.env, fmt::join(r.backends, ", "), r.horizon, r.sequences);
  const int checkpoints[] = {1, 5, 10, 50, 100, 200, 1000};
  auto table = [&](const std::vector<Divergence>& v) {
    std::string out = "| pair | metric |";
    std::vector<int> at;
    for (int c : checkpoints)
      if (c <= r.horizon) at.push_back(c);
    if (at.empty() || at.back() != r.horizon) at.push_back(r.horizon);
    for (int c : at) out += fmt::format(" step {} |", c);
    out += "\n|---|---|";
    for (std::size_t i = 0; i < at.size(); ++i) out += "---:|";
    out += "\n";
    for (const Divergence& d : v)
      for (int m = 0; m < 4; ++m) {
        out += fmt::format("| {} vs {} | {} |", d.a, d.b, kMetric[m]);
        for (int c : at)
          out += fmt::format(" {:.4g} |", field(d, m)[static_cast<std::size_t>(c - 1)]);
        out += "\n";
      }
    return out;
  };
  md +=
      "## Reference trace (qpos0, zero velocity, zero action)\n\n"
      "The spec's MuJoCo 2.2.2 reference traces (environments.md 4.5) start this way.\n\n" +
      table(r.rest);
  md += "\nRoot height after the last step:";
  for (std::size_t k = 0; k < r.backends.size(); ++k)
    md += fmt::format(" {} {:.4f} m;", r.backends[k], r.rest_height[k].back());
  md += "\n\n";
  files.figures.push_back(divergence_figure(r.rest, "rest", "divergence on the reference trace"));
  md += fmt::format("![]({}.png)\n\n", files.figures.back().stem);
  if (!r.random.empty()) {
    md += fmt::format("## Random resets and uniform random actions (mean over {} sequences)\n\n",
                      r.sequences) +
          table(r.random);
    files.figures.push_back(
        divergence_figure(r.random, "random", "divergence under random actions"));
    md += fmt::format("\n![]({}.png)\n\n", files.figures.back().stem);
  }
  if (!r.returns.empty()) {
    md += fmt::format(
        "## Returns on the test tasks ({} tasks)\n\n| backend | policy | episodes | mean | std "
        "|\n|---|---|---:|---:|---:|\n",
        r.tasks.size());
    for (const ReturnStats& s : r.returns)
      md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} |\n", s.backend, s.policy, s.episodes,
                        s.mean, s.std);
    md +=
        "\nThe same reset noise and the same random actions on every backend; the trained policy "
        "(when given) is "
        "the last behaviour checkpoint of each test task, acting deterministically.\n";
  }
  if (r.transfer) {
    const Transfer& t = *r.transfer;
    const TransferStats& src = t.source();
    md += fmt::format(
        "\n## Transfer gap: a meta-trained run on every backend\n\n`{}` ({}, seed {}), "
        "meta-trained on {}, "
        "meta-tested on each backend with its own evaluation seeds ({} test tasks; the datasets, "
        "and so the "
        "offline protocol's context, are {}'s). On {} this is the run's own final evaluation "
        "(results.json).\n\n"
        "| backend | np_online | offline | prior | np_online - {} |\n|---|---:|---:|---:|---:|\n",
        t.run_dir, t.algo, t.seed, t.trained_on, t.tasks.size(), t.trained_on, t.trained_on,
        t.trained_on);
    for (const TransferStats& s : t.per_backend)
      md += fmt::format("| {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", s.backend, s.np_online,
                        s.offline, s.prior, s.np_online - src.np_online);
  }
  return files;
}

}  // namespace csro::compare
