// Mlp<OutAct, Widths...>: a fully connected net with compile-time sizes.
//
//   Mlp<Act::identity, 46, 256, 256, 256, 1>   Q(s, a, z): 46 -> 256 -> 256 -> 256 -> 1
//   Mlp<Act::tanh, 47, 200, 200, 200, 40>     encoder, tanh output
//
// Widths lists every layer width in data-flow order (input first, output last). Hidden layers use
// ReLU, the output layer OutAct. Parameters, gradients and Adam moments live in the arena passed
// at construction (layout and threading: engine/nn/mlp_core.hpp). Activations live in a Tape, a
// separate object from an arena, so one net can hold several forwards before their backwards:
//
//   using Q = nn::Mlp<Act::identity, 46, 256, 256, 256, 1>;
//   Q q(arena, "q1");                                   // zero parameters
//   q.init(rng);                                        // rlkit init (spec 2)
//   Q::Tape<4096> on_data(arena, "q1.tape_b"), on_pi(arena, "q1.tape_pi");
//   q.forward(pool, x_b, rows, on_data);                // Q(s, a_b)
//   q.forward(pool, x_pi, rows, on_pi);                 // Q(s, a~)
//   q.zero_grad();
//   q.backward(pool, on_data, dq, nullptr);             // accumulates dL/dW
//   q.adam_step(pool);                                  // (or both: q.backward_step(...))
//   q.backward_input(pool, on_pi, dq_pi, dx_pi);        // dQ/dx only, gradients untouched
//
// A policy with two 6-wide heads (mean, log-std) is one Mlp<Act::identity, 40, 256, 256, 256, 12>
// initialised with init(rng, 1e-3f): output columns 0..5 are the mean head, 6..11 the log-std head
// (both U(-1e-3, 1e-3), spec 2); the caller splits the rows.
//
// Hot paths (forward, backward, backward_step, backward_input, zero_grad, adam_step, polyak_update,
// copy_params_from) are noexcept and allocate nothing. The ThreadPool is passed per call and must
// not be the pool of a parallel_for that is running the call (parallel_for is not reentrant).
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/core/fatal.hpp"
#include "engine/memory/views.hpp"
#include "engine/nn/dense.hpp"
#include "engine/nn/mlp_core.hpp"

namespace csro::nn {

// Output init bounds of spec 2: critics, encoders (3e-3) and the policy heads (1e-3).
inline constexpr float kOutInitBound = 3e-3f;
inline constexpr float kPolicyHeadInitBound = 1e-3f;

template <Act OutAct, int... Widths>
class Mlp {
  static_assert(sizeof...(Widths) >= 2, "an Mlp needs at least an input and an output width");
  static_assert(sizeof...(Widths) - 1 <= static_cast<std::size_t>(kMaxLayers));
  static_assert(((Widths > 0) && ...));

 public:
  static constexpr int kLayers = static_cast<int>(sizeof...(Widths)) - 1;
  static constexpr std::array<int, sizeof...(Widths)> kWidths{Widths...};
  static constexpr int kIn = kWidths.front();
  static constexpr int kOut = kWidths.back();
  static constexpr Act kOutAct = OutAct;
  static constexpr Act act_of(int l) noexcept { return l + 1 == kLayers ? OutAct : Act::relu; }
  static constexpr std::array<LayerShape, kLayers> kShapes = [] {
    std::array<LayerShape, kLayers> s{};
    for (int l = 0; l < kLayers; ++l) s[l] = LayerShape{kWidths[l], kWidths[l + 1], act_of(l)};
    return s;
  }();
  // unpadded parameter count, and the arena bytes the net itself takes
  static constexpr std::size_t kParamCount = param_count(kShapes);
  static constexpr std::size_t kArenaBytes = net_arena_bytes(kShapes);

  template <int I>
  using Layer = Dense<kWidths[I], kWidths[I + 1], act_of(I)>;

  // Activations (and, in train mode, gradient buffers) for up to MaxRows rows of this net.
  template <int MaxRows>
  class Tape {
    static_assert(MaxRows > 0);

   public:
    static constexpr int kMaxRows = MaxRows;
    static constexpr std::size_t arena_bytes(TapeMode mode = TapeMode::train) noexcept {
      return tape_arena_bytes(kShapes, MaxRows, mode);
    }
    Tape(Arena& arena, std::string_view name, TapeMode mode = TapeMode::train)
        : core_(arena, name, kShapes, MaxRows, mode) {}
    Tape(const Tape&) = delete;
    Tape& operator=(const Tape&) = delete;

    int rows() const noexcept { return core_.rows; }
    // the last forward's output, rows x kOut row-major
    const float* output() const noexcept { return core_.y[kLayers - 1]; }
    typename Batch<MaxRows, kOut>::Map out() const {
      return Batch<MaxRows, kOut>{core_.y[kLayers - 1]}.view(core_.rows);
    }
    // layer l's post-activation output (rows x width l+1)
    const float* activation(int l) const noexcept { return core_.y[l]; }
    TapeCore& core() noexcept { return core_; }

   private:
    TapeCore core_;
  };

  Mlp(Arena& arena, std::string_view name, const AdamConfig& adam = {})
      : core_(arena, name, kShapes, adam) {}

  void init(Rng& rng, float out_bound = kOutInitBound) { core_.init(rng, out_bound); }
  // The uniform draws init() takes: every weight, and the output layer's biases (hidden biases
  // start at 0.1 without a draw).
  static constexpr std::size_t kInitDraws = [] {
    std::size_t n = 0;
    for (const LayerShape& s : kShapes) n += static_cast<std::size_t>(s.in) * s.out;
    return n + static_cast<std::size_t>(kShapes.back().out);
  }();
  // Advances rng past init()'s draws without a net: a learner that lacks this net keeps the init
  // stream of the nets drawn after it (engine/learners/learner.hpp).
  static void skip_init(Rng& rng) noexcept {
    for (std::size_t i = 0; i < kInitDraws; ++i) (void)rng.uniform();
  }

  // x: rows x kIn row-major; returns the output (rows x kOut), which lives in the tape.
  template <int MaxRows>
  const float* forward(ThreadPool& pool, const float* x, int rows, Tape<MaxRows>& tape) noexcept {
    core_.forward(pool, x, rows, tape.core());
    return tape.output();
  }
  // dy: rows x kOut. Adds dL/dW, dL/db to the gradients; dx (rows x kIn) may be nullptr.
  template <int MaxRows>
  void backward(ThreadPool& pool, Tape<MaxRows>& tape, const float* dy, float* dx) noexcept {
    core_.backward(pool, tape.core(), dy, dx);
  }
  // backward() then adam_step() in one pass (MlpCore::backward_step): the same bytes.
  template <int MaxRows>
  void backward_step(ThreadPool& pool, Tape<MaxRows>& tape, const float* dy, float* dx) noexcept {
    core_.backward_step(pool, tape.core(), dy, dx);
  }
  // dx only; gradients are left as they are.
  template <int MaxRows>
  void backward_input(ThreadPool& pool, Tape<MaxRows>& tape, const float* dy, float* dx) noexcept {
    core_.backward_input(pool, tape.core(), dy, dx);
  }

  void zero_grad() noexcept { core_.zero_grad(); }
  void adam_step(ThreadPool& pool) noexcept { core_.adam_step(pool); }
  void copy_params_from(const Mlp& source) noexcept { core_.copy_params_from(source.core_); }
  void polyak_update(ThreadPool& pool, const Mlp& source, double tau) noexcept {
    core_.polyak_update(pool, source.core_, tau);
  }

  void save_params(std::vector<std::byte>& out) const { core_.save_params(out); }
  std::size_t load_params(std::span<const std::byte> in, std::string_view source) {
    return core_.load_params(in, source);
  }
  void save_optimizer(std::vector<std::byte>& out) const { core_.save_optimizer(out); }
  std::size_t load_optimizer(std::span<const std::byte> in, std::string_view source) {
    return core_.load_optimizer(in, source);
  }

  // Typed view of layer I. The mutable one marks the transposed weights stale (it may be written).
  template <int I>
  Layer<I> layer() noexcept {
    core_.mark_params_changed();
    return view<I>();
  }
  template <int I>
  Layer<I> layer() const noexcept {
    return view<I>();
  }

  MlpCore& core() noexcept { return core_; }
  const MlpCore& core() const noexcept { return core_; }

 private:
  template <int I>
  Layer<I> view() const noexcept {
    static_assert(I >= 0 && I < kLayers);
    Layer<I> d;
    d.w = core_.raw_params() + core_.w_offset(I);
    d.b = core_.raw_params() + core_.b_offset(I);
    d.dw = core_.raw_grads() + core_.w_offset(I);
    d.db = core_.raw_grads() + core_.b_offset(I);
    return d;
  }

  MlpCore core_;
};

// A standalone dense layer with its own optimizer.
template <int In, int Out, Act A>
using DenseNet = Mlp<A, In, Out>;

}  // namespace csro::nn
