// The run: options, the figures collected so far, the measured peaks, the output tables.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/rng.hpp"
#include "kernels/kernels.hpp"
#include "perf/harness.hpp"
#include "perf/peak.hpp"

namespace csro {
class TaskBuffer;
}

namespace csro::perf {

struct Context {
  Options opt;
  Figures figures;
  Peak peak[kernels::kVariantCount];
  Table peak_table{{"fma peak", "isa", "1 thread GFLOP/s", "2 threads GFLOP/s", "2t / 1t"}};
  Table kernel_table{{"kernel", "variant", "median us", "GFLOP/s", "% peak(1t)", "Melem/s"}};
  Table net_table{{"benchmark", "ours us", "ours GFLOP/s", "% peak", "eigen us", "torch us",
                   "eigen/ours", "torch/ours", "target"}};
  Table check_table{{"target", "figure", "value", "met"}};
  Table profile_table{{"workload (bench_profile.cpp)", "counters off us", "counters on us",
                       "overhead %", "timed calls", "ns per timed call"}};
  // non-empty when libtorch ran on a BLAS that makes its ratios no fair baseline (the reference
  // BLAS, or one we could not identify): printed beside every torch ratio (MachineInfo)
  std::string torch_ratio_note;

  // Percentages of peak are filled in at the end (finish_percentages), after the peak has been
  // measured a second time: the figure is the better of the two, so a load spike during one
  // measurement does not inflate every percentage.
  struct PctOfPeak {
    std::string figure;  // figure name of the GFLOP/s value
    kernels::Variant variant;
    int threads;
    Table* table;
    std::size_t row, col;
  };
  std::vector<PctOfPeak> pending_pct;

  double peak_t1(kernels::Variant v) const { return peak[static_cast<int>(v)].gflops_t1; }
  double peak_at(kernels::Variant v, int threads) const {
    const Peak& p = peak[static_cast<int>(v)];
    return threads >= 2 ? p.gflops_t2 : p.gflops_t1;
  }
};

// the uniforms of an envs::UniformSource (an env's reset noise) from a csro::Rng
inline float uniform01(void* rng) {
  return static_cast<Rng*>(rng)->uniform();
}

// first call measures, second call re-measures and keeps the better figure per ISA
void bench_peaks(Context& ctx);
void finish_percentages(Context& ctx);
void bench_kernels(Context& ctx);
void bench_nets(Context& ctx);
void check_nets(Context& ctx);       // after finish_percentages
void bench_envs(Context& ctx);       // env steps/s of the Box2D robots beside raw b2World::Step
void bench_physics(Context& ctx);    // speed against fidelity where env targets are missed
void bench_csro_step(Context& ctx);  // bench_trainer.cpp
void check_csro_step(Context& ctx);  // after finish_percentages
void bench_profile(Context& ctx);    // the profiling counters on and off (bench_profile.cpp)

// 30 tasks of random-action point-robot episodes (bench_trainer.cpp)
std::vector<std::unique_ptr<TaskBuffer>> random_point_data(int tasks, int episodes);

// The BLAS that provides sgemm_ in this process (the one libtorch's dense products call), asked
// of the dynamic linker at run time: Debian's libtorch links libblas.so.3, which is netlib's
// reference BLAS unless an alternative (OpenBLAS, BLIS, ...) is installed.
struct BlasInfo {
  std::string library;            // OpenBLAS's build string, "reference BLAS (netlib)", ...
  std::string path;               // the object providing sgemm_ as loaded ("" when none)
  std::string real_path;          // the same through symlinks (Debian's alternatives)
  std::optional<bool> optimised;  // false: the reference BLAS; nullopt: unidentified
};
BlasInfo loaded_blas();

// "machine": cpu model, cores, active kernel variant, compiler, build type, ...
struct MachineInfo {
  std::string cpu, compiler, build_type, kernels_active, kernels_compiled, eigen, torch;
  std::optional<BlasInfo> torch_blas;  // only when libtorch is in the build
  std::string torch_ratio_note;        // "" when the torch ratios are fair (or there are none)
  std::string date, loadavg, command;
  int cores = 0;
};
MachineInfo machine_info(const std::string& command);

}  // namespace csro::perf
