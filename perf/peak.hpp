// The FMA peak this machine reaches, measured in the same run as everything it is compared with.
//
// Each ISA has one loop of independent FMA chains (enough chains to cover the FMA latency times
// the number of FMA pipes), compiled in its own TU with that ISA's flags. "scalar" is std::fma as
// the reference kernels are compiled (no -mfma), the ceiling the ref variant can reach.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/kernels.hpp"
#include "perf/harness.hpp"

namespace csro::perf {

// Each runs `iters` iterations on the calling thread and returns a value that depends on every
// chain (so nothing is optimised away). flops_per_iter_* say how many flops one iteration does.
float fma_chains_scalar(std::int64_t iters) noexcept;
float fma_chains_avx2(std::int64_t iters) noexcept;
float fma_chains_avx512(std::int64_t iters) noexcept;
inline constexpr int kPeakChains = 12;
inline constexpr double kFlopsPerIterScalar = 2.0 * kPeakChains;
inline constexpr double kFlopsPerIterAvx2 = 2.0 * kPeakChains * 8;
inline constexpr double kFlopsPerIterAvx512 = 2.0 * kPeakChains * 16;

struct Peak {
  double gflops_t1 = 0.0;
  double gflops_t2 = 0.0;
};

// Measures the peak of a kernel variant's ISA with 1 and 2 threads; zeros when unavailable.
Peak measure_peak(const Options& opt, kernels::Variant v);

// The read floor: each sums n floats (n a multiple of 128) with the ISA's widest loads and
// independent accumulators, so it runs at the bandwidth of the cache level the buffer sits in.
float read_sum_scalar(const float* x, std::size_t n) noexcept;
float read_sum_avx2(const float* x, std::size_t n) noexcept;
float read_sum_avx512(const float* x, std::size_t n) noexcept;

// Microseconds (median) to read `floats` floats once on one thread with variant v's ISA, the
// buffer warm (read just before); the floor of any kernel that must read them all. 0 when v is
// unavailable.
double measure_read_floor_us(const Options& opt, kernels::Variant v, std::size_t floats);

}  // namespace csro::perf
