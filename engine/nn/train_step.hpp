// One supervised train step of an Mlp on a mean-squared-error loss: the unit a perf benchmark
// times and the nn tests drive. Not part of the CSRO losses (those live with the learners).
//
//   using Q = nn::Mlp<Act::identity, 46, 256, 256, 256, 1>;
//   Arena arena("bench", Q::kArenaBytes + nn::MseTrainStep<Q, 4096>::kArenaBytes);
//   Q q(arena, "q");  q.init(rng);
//   nn::MseTrainStep<Q, 4096> step(arena, "q.step");
//   float loss = step.run(pool, q, x, target, 4096);   // zero_grad, forward, MSE grad, backward,
//   Adam
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"

namespace csro::nn {

// loss = mean_i (y_i - t_i)^2 over count elements, accumulated in double in index order;
// dy_i = (y_i - t_i) * float(2 / count). dy may alias y.
inline float mse_loss_grad(std::size_t count, const float* y, const float* target,
                           float* dy) noexcept {
  if (count == 0) return 0.0f;
  const float scale = static_cast<float>(2.0 / static_cast<double>(count));
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const float d = y[i] - target[i];
    sum += static_cast<double>(d) * d;
    dy[i] = d * scale;
  }
  return static_cast<float>(sum / static_cast<double>(count));
}

template <class Net, int MaxRows>
class MseTrainStep {
 public:
  using Tape = typename Net::template Tape<MaxRows>;
  static constexpr std::size_t kArenaBytes =
      Tape::arena_bytes(TapeMode::train) +
      arena_round(static_cast<std::size_t>(MaxRows) * Net::kOut * sizeof(float));

  MseTrainStep(Arena& arena, std::string_view name)
      : tape_(arena, name),
        dy_(arena.alloc<float>(static_cast<std::size_t>(MaxRows) * Net::kOut,
                               std::string(name) + ".dy")) {}

  // x: rows x Net::kIn, target: rows x Net::kOut. Returns the loss before the step.
  float run(ThreadPool& pool, Net& net, const float* x, const float* target, int rows) noexcept {
    net.zero_grad();
    const float* y = net.forward(pool, x, rows, tape_);
    const float loss = mse_loss_grad(static_cast<std::size_t>(rows) * Net::kOut, y, target, dy_);
    net.backward_step(pool, tape_, dy_, nullptr);
    return loss;
  }

  Tape& tape() noexcept { return tape_; }

 private:
  Tape tape_;
  float* dy_;
};

}  // namespace csro::nn
