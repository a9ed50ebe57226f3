// numpy's legacy RandomState, for the task families' samplers (environments.md 1.5).
//
// The reference draws its tasks from numpy's global legacy RandomState. NumpyRandom reproduces
// it: MT19937 seeded as numpy's init_genrand (which is std::mt19937's seeding) and a double
// built from two 32-bit words as ((a >> 5) * 2^26 + (b >> 6)) / 2^53. std::mt19937's output is
// fixed by the standard (unlike <random>'s distributions), so with env.task_seed = 1234 the
// hopper/walker parameter sets are CSRO's own.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace csro::envs {

class NumpyRandom {
 public:
  explicit NumpyRandom(std::uint32_t seed) : mt_(seed) {}
  // numpy random_sample(): [0, 1) with 53 bits
  double random_sample() {
    const std::uint32_t a = static_cast<std::uint32_t>(mt_()) >> 5,
                        b = static_cast<std::uint32_t>(mt_()) >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }
  // numpy uniform(lo, hi) = lo + (hi - lo) * random_sample()
  double uniform(double lo, double hi) { return lo + (hi - lo) * random_sample(); }

 private:
  std::mt19937 mt_;
};

// numpy linspace(lo, hi, n) in double, the last point exactly hi.
std::vector<double> linspace(double lo, double hi, int n);

}  // namespace csro::envs
