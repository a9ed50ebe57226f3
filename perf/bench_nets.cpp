// The net benchmarks: each train step (and the batch-1 policy act) with 1 and 2 threads, ours
// against the Eigen baseline and libtorch in the same run, with the targets beside them.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <type_traits>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "perf/bench.hpp"
#include "perf/nets.hpp"
#include "perf/peak.hpp"

namespace csro::perf {

double forward_flops(const NetShape& s, int batch) {
  double macs = 0.0;
  for (int l = 0; l < s.layers(); ++l)
    macs += static_cast<double>(s.widths[static_cast<std::size_t>(l)]) *
            s.widths[static_cast<std::size_t>(l) + 1];
  return 2.0 * macs * batch;
}

double step_flops(const NetShape& s, int batch) {
  const double first = 2.0 * s.widths[0] * s.widths[1] * batch;  // no backward-data for layer 0
  return 3.0 * forward_flops(s, batch) - first;
}

Problem make_problem(const NetShape& s, int batch, unsigned seed) {
  Problem p;
  p.shape = s;
  p.batch = batch;
  Rng rng(seed, "perf.problem", static_cast<std::uint64_t>(batch));
  p.x.resize(static_cast<std::size_t>(batch) * s.in());
  for (float& v : p.x) v = rng.uniform(-1.0f, 1.0f);
  p.target.resize(static_cast<std::size_t>(batch) * s.out());
  for (float& v : p.target) v = rng.uniform(-1.0f, 1.0f);
  for (int l = 0; l < s.layers(); ++l) {
    const int in = s.widths[static_cast<std::size_t>(l)];
    const int out = s.widths[static_cast<std::size_t>(l) + 1];
    const float bound = 1.0f / std::sqrt(static_cast<float>(in));  // torch's Linear default
    std::vector<float> w(static_cast<std::size_t>(in) * out), b(static_cast<std::size_t>(out));
    for (float& v : w) v = rng.uniform(-bound, bound);
    for (float& v : b) v = rng.uniform(-bound, bound);
    p.w.push_back(std::move(w));
    p.b.push_back(std::move(b));
  }
  return p;
}

#if !defined(CSRO_PERF_HAVE_TORCH)
std::unique_ptr<StepRunner> make_torch_step(const Problem&, int) {
  return nullptr;
}
std::unique_ptr<ActRunner> make_torch_act(const Problem&, int) {
  return nullptr;
}
std::string torch_version() {
  return "";
}
#endif

namespace {

constexpr double kNone = -1.0;

// lets the previous implementation's spinning threads (our pool, OpenMP) go to sleep
void settle() {
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
}

// issue 20's targets: shown beside the net table's row, judged by check_nets once the peaks
// (and so the % of peak) are in
struct NetTarget {
  const char* row;     // the net table row it stands beside
  const char* text;    // what the target says
  const char* figure;  // the figure it judges
  double bound;        // at least (at_least) or at most; plus `base`'s value when given
  bool at_least;
  const char* unit;
  const char* base = nullptr;  // a figure measured in the same run (the batch-1 read floor)
};
constexpr NetTarget kNetTargets[] = {
    {"q_step_b256_t1", ">= 70% of 1t FMA peak", "q_step_b256_t1_pct_peak", 70.0, true, "%"},
    {"q_step_b256_t2", ">= 1.7x (2t vs 1t)", "q_step_b256_scaling_x", 1.7, true, "x"},
    {"enc_step_n1024_t2", ">= 70% of 2t FMA peak", "enc_step_n1024_t2_pct_peak", 70.0, true, "%"},
    {"policy_step_b256_t2", ">= 1.6x (2t vs 1t)", "policy_step_b256_scaling_x", 1.6, true, "x"},
    {"policy_b1_forward", "<= read floor + 1 us", "policy_b1_forward_us", 1.0, false, " us",
     "policy_b1_read_floor_us"},
};

std::string target_text(const std::string& row) {
  for (const NetTarget& t : kNetTargets)
    if (row == t.row) return t.text;
  return "";
}

struct Row {
  double ours = kNone, eigen = kNone, torch = kNone;
};

std::string us_or_dash(double v) {
  return v > 0.0 ? fmt_num(v, v < 100.0 ? 2 : 1) : "-";
}
std::string ratio_or_dash(double base, double ours) {
  return base > 0.0 && ours > 0.0 ? fmt_num(base / ours, 2) + "x" : "-";
}

void record(Context& ctx, const std::string& key, const Row& r, double flops, int threads) {
  std::string gflops = "-";
  if (r.ours > 0.0) {
    ctx.figures.set(key + "_us", r.ours);
    if (flops > 0.0) {
      const double g = flops / (r.ours * 1e3);
      ctx.figures.set(key + "_gflops", g);
      gflops = fmt_num(g, 2);
    }
  }
  if (r.eigen > 0.0) {
    ctx.figures.set("eigen_" + key + "_us", r.eigen);
    if (flops > 0.0) ctx.figures.set("eigen_" + key + "_gflops", flops / (r.eigen * 1e3));
    if (r.ours > 0.0) ctx.figures.set("ratio_eigen_over_ours_" + key + "_x", r.eigen / r.ours);
  }
  if (r.torch > 0.0) {
    ctx.figures.set("torch_" + key + "_us", r.torch);
    if (flops > 0.0) ctx.figures.set("torch_" + key + "_gflops", flops / (r.torch * 1e3));
    if (r.ours > 0.0) ctx.figures.set("ratio_torch_over_ours_" + key + "_x", r.torch / r.ours);
  }
  // a torch ratio measured on a BLAS that is no fair baseline carries the note's mark (main.cpp
  // prints the note under the table)
  std::string torch_ratio = ratio_or_dash(r.torch, r.ours);
  if (torch_ratio != "-" && !ctx.torch_ratio_note.empty()) torch_ratio += " *";
  const std::size_t row = ctx.net_table.row(
      {key, us_or_dash(r.ours), gflops, "-", us_or_dash(r.eigen), us_or_dash(r.torch),
       ratio_or_dash(r.eigen, r.ours), torch_ratio, target_text(key)});
  if (r.ours > 0.0 && flops > 0.0)
    ctx.pending_pct.push_back(
        {key + "_gflops", kernels::active().variant, threads, &ctx.net_table, row, 3});
}

template <class Runner>
double time_runner(const Context& ctx, std::unique_ptr<Runner> runner) {
  if (!runner) return kNone;
  const Timing t = measure(ctx.opt, [&] {
    if constexpr (std::is_same_v<Runner, StepRunner>)
      runner->step();
    else
      runner->act();
  });
  runner.reset();
  settle();
  return t.median_us;
}

void bench_step(Context& ctx, const NetShape& shape, int batch, const std::string& base) {
  const Problem p = make_problem(shape, batch, 1);
  for (int threads : {1, 2}) {
    const std::string key = base + "_t" + std::to_string(threads);
    if (!selected(ctx.opt, key)) continue;
    std::fprintf(stderr, "  %s\n", key.c_str());
    Row r;
    {
      ThreadPool pool(threads);
      r.ours = time_runner(ctx, make_ours_step(p, pool));
    }
    r.eigen = time_runner(ctx, make_eigen_step(p, threads));
    r.torch = time_runner(ctx, make_torch_step(p, threads));
    record(ctx, key, r, step_flops(shape, batch), threads);
  }
}

// The policy's parameter count: what a batch-1 forward must read at least once
std::size_t param_floats(const NetShape& s) {
  std::size_t n = 0;
  for (int l = 0; l < s.layers(); ++l) {
    const auto in = static_cast<std::size_t>(s.widths[static_cast<std::size_t>(l)]);
    const auto out = static_cast<std::size_t>(s.widths[static_cast<std::size_t>(l) + 1]);
    n += in * out + out;
  }
  return n;
}

void bench_act(Context& ctx) {
  const Problem p = make_problem(kPolicyNet, 1, 2);
  if (selected(ctx.opt, "policy_b1_read_floor")) {
    const std::size_t floats = param_floats(kPolicyNet);
    const double floor = measure_read_floor_us(ctx.opt, kernels::active().variant, floats);
    ctx.figures.set("policy_b1_read_floor_us", floor);
    ctx.figures.set("policy_b1_read_floor_gbs", 4.0 * static_cast<double>(floats) / (floor * 1e3));
    ctx.net_table.row({"policy_b1_read_floor", us_or_dash(floor), "-", "-", "-", "-", "-", "-",
                       "reads " + fmt_num(4.0 * static_cast<double>(floats) / 1024.0, 0) + " KiB"});
  }
  for (int threads : {1, 2}) {
    const std::string key = threads == 1 ? "policy_b1_forward" : "policy_b1_forward_t2";
    if (!selected(ctx.opt, key)) continue;
    std::fprintf(stderr, "  %s\n", key.c_str());
    Row r;
    {
      ThreadPool pool(threads);
      r.ours = time_runner(ctx, make_ours_act(p, pool));
    }
    r.eigen = time_runner(ctx, make_eigen_act(p, threads));
    r.torch = time_runner(ctx, make_torch_act(p, threads));
    record(ctx, key, r, forward_flops(kPolicyNet, 1), threads);
  }
}

// 2 threads against 1 on the same step, for each implementation measured
void scaling(Context& ctx, const std::string& base) {
  for (const std::string prefix : {"", "eigen_", "torch_"}) {
    const std::string k1 = prefix + base + "_t1_us", k2 = prefix + base + "_t2_us";
    if (!ctx.figures.has(k1) || !ctx.figures.has(k2)) continue;
    ctx.figures.set(prefix + base + "_scaling_x", ctx.figures.get(k1) / ctx.figures.get(k2));
  }
}

}  // namespace

void bench_nets(Context& ctx) {
  bench_step(ctx, kQNet, 256, "q_step_b256");
  bench_step(ctx, kQNet, 4096, "q_step_b4096");
  bench_step(ctx, kPolicyNet, 256, "policy_step_b256");
  bench_step(ctx, kEncoderNet, 1024, "enc_step_n1024");
  bench_act(ctx);
  for (const char* base : {"q_step_b256", "q_step_b4096", "enc_step_n1024", "policy_step_b256"})
    scaling(ctx, base);
}

void check_nets(Context& ctx) {
  for (const NetTarget& t : kNetTargets) {
    if (!ctx.figures.has(t.figure)) continue;
    double bound = t.bound;
    std::string what = t.text;
    if (t.base) {
      if (!ctx.figures.has(t.base)) continue;
      const double base = ctx.figures.get(t.base);
      bound += base;
      what += " (" + fmt_num(base, 2) + " + " + fmt_num(t.bound, 0) + ")";
    }
    const double v = ctx.figures.get(t.figure);
    const bool met = t.at_least ? v >= bound : v <= bound;
    ctx.check_table.row({what, t.figure, fmt_num(v, 2) + t.unit, met ? "yes" : "NO"});
  }
}

}  // namespace csro::perf
