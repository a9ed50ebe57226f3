// csro_bench: kernels per variant against the measured FMA peak, the nets' train steps against
// plain Eigen and (when installed) libtorch, all in one run. Prints the tables; --json FILE also
// writes {"figures": {name: value}, "torch_ratio_note": ..., "machine": {..., "torch_blas": ...}}:
// the BLAS libtorch actually ran on, and why its ratios are no baseline when it is the reference
// one. See perf/README.md.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "perf/bench.hpp"
#include "perf/nets.hpp"

namespace {

constexpr const char* kUsage =
    "usage: csro_bench [--quick] [--filter REGEX] [--json FILE] [--markdown]\n"
    "  --quick         fewer and shorter samples (about a minute)\n"
    "  --filter REGEX  only benchmarks whose name matches (e.g. 'q_step', 'kern_avx512_gemm')\n"
    "  --json FILE     also write the figures and the machine as JSON\n"
    "  --markdown      print the tables as markdown (for perf/README.md)\n";

}  // namespace

namespace csro::perf {

void bench_peaks(Context& ctx) {
  for (kernels::Variant v :
       {kernels::Variant::ref, kernels::Variant::avx2, kernels::Variant::avx512}) {
    if (!kernels::available(v)) continue;
    Peak& p = ctx.peak[static_cast<int>(v)];
    const Peak now = measure_peak(ctx.opt, v);
    p.gflops_t1 = std::max(p.gflops_t1, now.gflops_t1);
    p.gflops_t2 = std::max(p.gflops_t2, now.gflops_t2);
  }
}

void finish_percentages(Context& ctx) {
  for (kernels::Variant v :
       {kernels::Variant::ref, kernels::Variant::avx2, kernels::Variant::avx512}) {
    if (!kernels::available(v)) continue;
    const Peak& p = ctx.peak[static_cast<int>(v)];
    const std::string isa = v == kernels::Variant::ref
                                ? "scalar std::fma (libm call, as ref is built)"
                                : std::string(kernels::name(v));
    const std::string key = "fma_peak_" + std::string(kernels::name(v));
    ctx.figures.set(key + "_t1_gflops", p.gflops_t1);
    ctx.figures.set(key + "_t2_gflops", p.gflops_t2);
    ctx.peak_table.row({std::string(kernels::name(v)), isa, fmt_num(p.gflops_t1, 1),
                        fmt_num(p.gflops_t2, 1), fmt_num(p.gflops_t2 / p.gflops_t1, 2) + "x"});
  }
  // the peak of the variant the nets run on, under the names
  const Peak& active = ctx.peak[static_cast<int>(kernels::active().variant)];
  ctx.figures.set("fma_peak_t1_gflops", active.gflops_t1);
  ctx.figures.set("fma_peak_t2_gflops", active.gflops_t2);
  for (const Context::PctOfPeak& p : ctx.pending_pct) {
    const double peak = ctx.peak_at(p.variant, p.threads);
    if (peak <= 0.0 || !ctx.figures.has(p.figure)) continue;
    const double pct = 100.0 * ctx.figures.get(p.figure) / peak;
    std::string name = p.figure.substr(0, p.figure.size() - std::string("_gflops").size());
    ctx.figures.set(name + "_pct_peak", pct);
    p.table->set(p.row, p.col, fmt_num(pct, 1));
  }
}

}  // namespace csro::perf

int main(int argc, char** argv) {
  using namespace csro::perf;
  Context ctx;
  std::string command = "csro_bench";
  for (int i = 1; i < argc; ++i) {
    command += " ";
    command += argv[i];
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "csro_bench: %s needs a value\n%s", flag, kUsage);
        std::exit(2);
      }
      command += " ";
      command += argv[i + 1];
      return argv[++i];
    };
    if (a == "--quick") {
      ctx.opt.quick = true;
    } else if (a == "--filter") {
      ctx.opt.filter = value("--filter");
    } else if (a == "--markdown") {
      ctx.opt.markdown = true;
    } else if (a == "--json") {
      ctx.opt.json_path = value("--json");
    } else if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      std::fprintf(stderr, "csro_bench: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  try {
    (void)std::regex(ctx.opt.filter);
  } catch (const std::regex_error& e) {
    std::fprintf(stderr, "csro_bench: --filter '%s' is not a regex: %s\n", ctx.opt.filter.c_str(),
                 e.what());
    return 2;
  }

  const MachineInfo m = machine_info(command);
  std::printf("csro_bench  %s\n", command.c_str());
  std::printf("machine: %s, %d cores, kernels %s (available %s), %s, %s, Eigen %s, torch %s\n",
              m.cpu.c_str(), m.cores, m.kernels_active.c_str(), m.kernels_compiled.c_str(),
              m.compiler.c_str(), m.build_type.c_str(), m.eigen.c_str(),
              m.torch.empty() ? "not built" : m.torch.c_str());
  if (m.torch_blas) {
    const BlasInfo& b = *m.torch_blas;
    std::string where = b.path;
    if (b.real_path != b.path) where += " -> " + b.real_path;
    const char* optimised = b.optimised == true    ? "optimised"
                            : b.optimised == false ? "NOT optimised"
                                                   : "optimised: unknown";
    std::printf("torch blas: %s%s%s, %s\n", b.library.c_str(), where.empty() ? "" : ", ",
                where.c_str(), optimised);
  } else {
    std::printf("torch blas: no torch baseline measured (libtorch not in this build)\n");
  }
  if (!m.torch_ratio_note.empty()) std::printf("WARNING: %s\n", m.torch_ratio_note.c_str());
  ctx.torch_ratio_note = m.torch_ratio_note;
  std::printf("loadavg at start: %s\n\n", m.loadavg.c_str());
  std::fflush(stdout);

  std::fprintf(stderr, "fma peaks...\n");
  bench_peaks(ctx);  // always: the kernels' and nets' % of peak need it
  std::fprintf(stderr, "kernels...\n");
  bench_kernels(ctx);
  std::fprintf(stderr, "nets...\n");
  bench_nets(ctx);
  std::fprintf(stderr, "csro step...\n");
  bench_csro_step(ctx);
  std::fprintf(stderr, "envs...\n");
  bench_envs(ctx);
  std::fprintf(stderr, "physics settings...\n");
  bench_physics(ctx);
  std::fprintf(stderr, "profiling counters...\n");
  bench_profile(ctx);
  std::fprintf(stderr, "fma peaks again...\n");
  bench_peaks(ctx);
  finish_percentages(ctx);
  check_nets(ctx);
  check_csro_step(ctx);

  auto show = [&](const Table& t) { return ctx.opt.markdown ? t.markdown() : t.str(); };
  std::printf("%s\n", show(ctx.peak_table).c_str());
  if (!ctx.kernel_table.empty()) std::printf("%s\n", show(ctx.kernel_table).c_str());
  if (!ctx.net_table.empty()) {
    std::printf("%s", show(ctx.net_table).c_str());
    std::printf(
        "(eigen/ours, torch/ours: how many times longer the baseline takes; > 1 = ours faster."
        " GFLOP/s counts the three dense products per layer; %% peak is of the active"
        " variant's FMA peak at the same thread count)\n");
    if (!ctx.torch_ratio_note.empty())
      std::printf("* torch/ours: %s\n", ctx.torch_ratio_note.c_str());
    std::printf("\n");
  }
  if (!ctx.profile_table.empty()) {
    std::printf("%s", show(ctx.profile_table).c_str());
    std::printf(
        "(the profiling counters off, as with CSRO_PROFILE=0, and on, as in every csro run; best "
        "median of 3 alternating measurements each; ns per timed call = (on - off) / timed calls)"
        "\n\n");
  }
  if (!ctx.check_table.empty()) std::printf("%s\n", show(ctx.check_table).c_str());

  if (!ctx.opt.json_path.empty()) {
    nlohmann::json j;
    j["figures"] = nlohmann::json::object();
    for (const auto& [name, v] : ctx.figures.all()) j["figures"][name] = v;
    // beside the figures: what the ratio_torch_over_ours_* (and torch_*_scaling_x) are worth
    if (m.torch.empty())
      j["torch_ratio_note"] =
          "no torch baseline measured: libtorch is not in this build (./setup.sh --with-torch)";
    else if (!m.torch_ratio_note.empty())
      j["torch_ratio_note"] = m.torch_ratio_note;
    else
      j["torch_ratio_note"] = nullptr;
    nlohmann::json torch_blas = nullptr;
    if (m.torch_blas) {
      const BlasInfo& b = *m.torch_blas;
      torch_blas = {
          {"library", b.library},
          {"path", b.path.empty() ? nlohmann::json(nullptr) : nlohmann::json(b.path)},
          {"real_path",
           b.real_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(b.real_path)},
          {"optimised", b.optimised ? nlohmann::json(*b.optimised) : nlohmann::json(nullptr)}};
      if (!m.torch_ratio_note.empty()) torch_blas["torch_ratio_note"] = m.torch_ratio_note;
    }
    j["machine"] = {{"cpu", m.cpu},
                    {"cores", m.cores},
                    {"kernel_variant", m.kernels_active},
                    {"kernel_variants_available", m.kernels_compiled},
                    {"compiler", m.compiler},
                    {"build_type", m.build_type},
                    {"eigen", m.eigen},
                    {"torch", m.torch.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.torch)},
                    {"torch_blas", torch_blas},
                    {"date", m.date},
                    {"loadavg_at_start", m.loadavg},
                    {"command", m.command},
                    {"quick", ctx.opt.quick}};
    std::ofstream out(ctx.opt.json_path);
    out << j.dump(2) << '\n';
    if (!out) {
      std::fprintf(stderr, "csro_bench: cannot write %s\n", ctx.opt.json_path.c_str());
      return 1;
    }
    std::printf("wrote %s\n", ctx.opt.json_path.c_str());
  }
  return 0;
}
