#include "perf/peak.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <thread>

namespace csro::perf {
namespace {

// one ISA's FMA chains and its read floor loop
struct Loop {
  float (*fn)(std::int64_t) noexcept = nullptr;
  double flops_per_iter = 0.0;
  float (*read)(const float*, std::size_t) noexcept = nullptr;
};

Loop loop_for(kernels::Variant v) {
  switch (v) {
    case kernels::Variant::ref:
      return {fma_chains_scalar, kFlopsPerIterScalar, read_sum_scalar};
#if defined(CSRO_HAVE_AVX2)
    case kernels::Variant::avx2:
      return {fma_chains_avx2, kFlopsPerIterAvx2, read_sum_avx2};
#endif
#if defined(CSRO_HAVE_AVX512)
    case kernels::Variant::avx512:
      return {fma_chains_avx512, kFlopsPerIterAvx512, read_sum_avx512};
#endif
    default:
      return {};
  }
}

std::atomic<float> g_sink{0.0f};

}  // namespace

Peak measure_peak(const Options& opt, kernels::Variant v) {
  Peak p;
  if (!kernels::available(v)) return p;
  const Loop loop = loop_for(v);
  if (!loop.fn) return p;
  // about 2 ms per call on a vector ISA, so thread start-up is noise in the 2-thread figure
  const std::int64_t iters = v == kernels::Variant::ref ? 200'000 : 1'000'000;
  const double flops = loop.flops_per_iter * static_cast<double>(iters);

  const Timing t1 = measure(opt, [&] { g_sink.store(loop.fn(iters), std::memory_order_relaxed); });
  p.gflops_t1 = flops / (t1.median_us * 1e3);

  // two threads, each running the same loop: a fresh thread per call keeps this independent of
  // the engine's pool (what the pool adds is measured by the net steps)
  const Timing t2 = measure(opt, [&] {
    std::thread other([&] { g_sink.store(loop.fn(iters), std::memory_order_relaxed); });
    const float mine = loop.fn(iters);
    other.join();
    g_sink.store(mine, std::memory_order_relaxed);
  });
  p.gflops_t2 = 2.0 * flops / (t2.median_us * 1e3);
  return p;
}

double measure_read_floor_us(const Options& opt, kernels::Variant v, std::size_t floats) {
  if (!kernels::available(v)) return 0.0;
  const auto read = loop_for(v).read;
  if (!read) return 0.0;
  const std::size_t n = (floats + 127) / 128 * 128;
  // 64-byte aligned, as the arena holds the weights: from a vector's 16-byte alignment every
  // zmm load (and every other ymm load) splits two cache lines, and the floor moved by 1.5x with
  // where malloc put it
  std::unique_ptr<float, decltype(&std::free)> buffer(
      static_cast<float*>(std::aligned_alloc(64, n * sizeof(float))), &std::free);
  if (!buffer) return 0.0;
  std::fill(buffer.get(), buffer.get() + n, 1e-3f);
  const float* x = buffer.get();
  g_sink.store(read(x, n), std::memory_order_relaxed);  // warm
  return measure(opt, [&] { g_sink.store(read(x, n), std::memory_order_relaxed); }).median_us;
}

}  // namespace csro::perf
