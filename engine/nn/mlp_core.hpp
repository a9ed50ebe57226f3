// The shape-generic engine behind Mlp<...> (engine/nn/mlp.hpp): a stack of dense layers described
// by a run-time list of shapes. Mlp<> supplies the shapes at compile time and the typed views; all
// the arithmetic lives here, compiled once. Use Mlp<>, not this class, in learners.
//
// Memory. Everything is carved from the arena passed at construction, in five allocations:
//   <name>.params  [W0 b0 W1 b1 ...]   W_l is in_l x out_l row-major (the forward is x W + b)
//   <name>.grads   same layout          accumulated by backward(), cleared by zero_grad()
//   <name>.adam_m, <name>.adam_v        same layout, Adam moments
//   <name>.wt      [W0^T W1^T ...]      transposed weights for backward-data (out_l x in_l)
// Each tensor starts on a 64-byte boundary (16 floats); the padding floats are zero and stay zero
// under Adam and polyak (zero grad, zero moments), so whole-block operations are safe.
//
// Threading and determinism. Work is split by output, with partitions fixed by the problem size:
// forward and backward-data over rows in chunks of kRowChunk rows (each chunk runs every layer
// for its rows), weight gradients over kGradRows x kGradCols tiles of each dW (one gemm over all
// batch rows per tile; the tiles of the first tile row also do the bias columns), Adam and polyak
// over kParamGrain floats. Each output element is one kernel chain, so results are the same bytes
// for every thread count. (Tile shapes from 32x256 to 128x256 and 64x64 measured the same within
// noise for the 46-256-256-256-1 critic at 4096 rows; 64x64 gives the most tasks.)
//
// Transposed weights. backward-data needs B = W^T (the kernel's B is contiguous along its output
// axis). W^T is cached and refreshed lazily: any parameter change (init, Adam, copy, polyak, load,
// mutable access) marks it stale, and the next backward that needs a layer's W^T transposes it
// first. Measured: the three 256x256 transposes of the critic take ~0.1 ms against ~17 ms for
// its 4096-row backward (AVX-512, one thread), so the cost is noise either way; the cache spares
// nets that backpropagate several times per step, and target nets never pay for it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/bytes.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/adam.hpp"
#include "kernels/kernels.hpp"

namespace csro::nn {

using kernels::Act;

inline constexpr int kMaxLayers = 8;
inline constexpr int kRowChunk = 64;  // rows per forward / backward-data task
inline constexpr int kGradRows = 64;  // dW rows (input features) per weight-gradient task
inline constexpr int kGradCols = 64;  // dW columns per weight-gradient task
inline constexpr std::size_t kParamGrain = 16384;  // floats per Adam / polyak task

struct LayerShape {
  int in = 0, out = 0;
  Act act = Act::identity;
};

// Floats rounded up to a 64-byte multiple.
constexpr std::size_t pad16(std::size_t floats) noexcept {
  return (floats + 15) / 16 * 16;
}
constexpr std::size_t arena_round(std::size_t bytes) noexcept {
  return (bytes + Arena::kAlign - 1) / Arena::kAlign * Arena::kAlign;
}
// Padded floats of one parameter block (all W and b).
constexpr std::size_t param_block_floats(std::span<const LayerShape> shapes) noexcept {
  std::size_t n = 0;
  for (const LayerShape& s : shapes)
    n += pad16(static_cast<std::size_t>(s.in) * s.out) + pad16(static_cast<std::size_t>(s.out));
  return n;
}
// Unpadded parameter count (what PyTorch would report).
constexpr std::size_t param_count(std::span<const LayerShape> shapes) noexcept {
  std::size_t n = 0;
  for (const LayerShape& s : shapes) n += static_cast<std::size_t>(s.in) * s.out + s.out;
  return n;
}
// Arena bytes the net's own storage takes (params, grads, two moments, transposed weights).
constexpr std::size_t net_arena_bytes(std::span<const LayerShape> shapes) noexcept {
  std::size_t wt = 0;
  for (const LayerShape& s : shapes) wt += pad16(static_cast<std::size_t>(s.in) * s.out);
  return 4 * arena_round(param_block_floats(shapes) * sizeof(float)) +
         arena_round(wt * sizeof(float));
}

enum class TapeMode : std::uint8_t {
  train,      // activations and gradient buffers: forward then backward / backward_input
  inference,  // activations only: forward, never backward (half the memory)
};

// Bytes of a tape for max_rows rows.
constexpr std::size_t tape_arena_bytes(std::span<const LayerShape> shapes, int max_rows,
                                       TapeMode mode) noexcept {
  std::size_t n = 0;
  for (const LayerShape& s : shapes)
    n += arena_round(static_cast<std::size_t>(max_rows) * s.out * sizeof(float));
  return mode == TapeMode::train ? 2 * n : n;
}

class MlpCore;

// What one forward pass leaves for its backward: the input pointer (the caller's memory, which
// must stay unchanged until the backward), the row count, each layer's output Y_l and, in train
// mode, one gradient buffer G_l per layer (same shape as Y_l). Several tapes of one net can hold
// several forwards at once.
struct TapeCore {
  TapeCore(Arena& arena, std::string_view name, std::span<const LayerShape> shapes, int max_rows,
           TapeMode mode);

  const MlpCore* owner = nullptr;  // the net of the last forward
  const float* x = nullptr;
  int rows = 0;
  int max_rows = 0;
  int layers = 0;
  TapeMode mode = TapeMode::train;
  float* y[kMaxLayers]{};
  float* g[kMaxLayers]{};
};

class MlpCore {
 public:
  // Carves the net's storage from `arena` (see the header comment); parameters start at zero,
  // call init(). Throws csro::Error on an unusable shape list.
  MlpCore(Arena& arena, std::string_view name, std::span<const LayerShape> shapes,
          const AdamConfig& adam);
  MlpCore(const MlpCore&) = delete;
  MlpCore& operator=(const MlpCore&) = delete;

  // rlkit initialisation (spec section 2), drawn from `rng` in this fixed order: for each layer
  // in turn, its weights in storage order (row-major in x out), then, for the output layer only,
  // its biases. Hidden layers: W ~ U(-1/sqrt(out), 1/sqrt(out)) (rlkit's fanin_init takes
  // dimension 0 of the torch weight, out_features), b = 0.1. Output layer: W, b ~
  // U(-out_bound, out_bound). Also clears gradients, moments and the Adam step count.
  void init(Rng& rng, float out_bound);

  // y = act_L(... relu(x W0 + b0) ...) for rows x in_0 inputs; the output (rows x out_L) is
  // tape.y[last]. x must stay valid and unchanged until the tape's backward.
  void forward(ThreadPool& pool, const float* x, int rows, TapeCore& tape) noexcept;
  // Backpropagates dy (rows x out_L) through the tape's forward: adds the weight and bias
  // gradients into grads() (so several losses can accumulate) and, if dx is non-null, writes
  // d/dx (rows x in_0). Uses the tape's gradient buffers; dy may alias none of the tape.
  void backward(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx) noexcept;
  // backward(), then adam_step(), in one pass: each weight-gradient tile takes the Adam step of
  // its own parameters as soon as its gradient is complete (gradients accumulated by earlier
  // backwards count too). The same bytes as the two calls, one parallel region fewer.
  void backward_step(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx) noexcept;
  // The same without touching the gradients: only dx (e.g. dQ/da for the policy loss).
  void backward_input(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx) noexcept;

  // The weight gradient of a loss of the input gradient (a true gradient penalty): after
  // backward_input(dy = 1) on a one-output net, tape.g[l] holds delta_l = dc/dp_l and dc/dx =
  // delta_0 W_0^T. Given v (rows x in_0) = dL/d(dc/dx), adds dL/dW_l into the gradients:
  //   dW_0 += v^T delta_0,  rho_0 = (v W_0) * m_0,  dW_l += rho_{l-1}^T delta_l,
  //   rho_l = (rho_{l-1} W_l) * m_l,
  // with m_l the ReLU masks of the hidden layers (locally constant, so the biases get nothing).
  // Exact for ReLU hidden layers; rho_a and rho_b hold rows x (widest hidden layer) floats each.
  // Single-threaded gemms: the result does not depend on any thread count.
  void input_gradient_backward(const TapeCore& tape, const float* v, float* rho_a,
                               float* rho_b) noexcept;

  void zero_grad() noexcept;
  // One Adam step over every parameter with the accumulated gradients; increments the step count.
  void adam_step(ThreadPool& pool) noexcept;
  // Parameters only (not gradients, moments or the step count). Shapes must match.
  void copy_params_from(const MlpCore& source) noexcept;
  // this <- (1 - tau) * this + tau * source, elementwise in float with tau and 1 - tau rounded to
  // float, as torch's soft_update: target * (1.0 - tau) + source * tau (spec 3.10).
  void polyak_update(ThreadPool& pool, const MlpCore& source, double tau) noexcept;

  // Serialisation (core/bytes.hpp: little-endian, field by field; a set-up path, allocates):
  //   params:    "csro.mlp" u32 version u32 layers {u32 in, u32 out}* then per layer W, b
  //   optimizer: "csro.adm" u32 version u32 layers {u32 in, u32 out}* i64 step, then per layer
  //              m_W, m_b, then per layer v_W, v_b
  // load_* validates the whole header before changing anything; a bad tag, a layer-count or shape
  // mismatch or a short buffer throws csro::Error (file = source, key = <name>.layer<i>, expected
  // and found shapes as "46x256"). They return the bytes consumed.
  void save_params(std::vector<std::byte>& out) const;
  std::size_t load_params(std::span<const std::byte> in, std::string_view source);
  void save_optimizer(std::vector<std::byte>& out) const;
  std::size_t load_optimizer(std::span<const std::byte> in, std::string_view source);

  // ---- access ---------------------------------------------------------------------------------
  int layers() const noexcept { return count_; }
  const LayerShape& shape(int l) const noexcept { return layer_[l].shape; }
  std::string_view name() const noexcept { return name_; }
  std::size_t block_floats() const noexcept { return block_; }
  // The padded blocks. The mutable params() marks the transposed weights stale.
  std::span<const float> params() const noexcept { return {params_, block_}; }
  std::span<float> params() noexcept {
    mark_params_changed();
    return {params_, block_};
  }
  std::span<const float> grads() const noexcept { return {grads_, block_}; }
  std::span<float> grads() noexcept { return {grads_, block_}; }
  std::span<const float> adam_m() const noexcept { return {m_, block_}; }
  std::span<const float> adam_v() const noexcept { return {v_, block_}; }
  // Offsets (in floats) of layer l's W and b within every block.
  std::size_t w_offset(int l) const noexcept { return layer_[l].w; }
  std::size_t b_offset(int l) const noexcept { return layer_[l].b; }
  std::int64_t adam_steps() const noexcept { return step_; }
  const AdamConfig& adam_config() const noexcept { return adam_; }
  void set_lr(double lr) noexcept { adam_.lr = lr; }
  void mark_params_changed() noexcept;
  // Raw block pointers for typed views; writing through them needs mark_params_changed().
  float* raw_params() const noexcept { return params_; }
  float* raw_grads() const noexcept { return grads_; }

 private:
  struct Layer {
    LayerShape shape;
    std::size_t w = 0, b = 0;  // offsets in floats into each block
    float* wt = nullptr;       // out x in
    bool wt_fresh = false;
  };

  void backward_impl(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx, bool weights,
                     const kernels::AdamArgs* adam) noexcept;
  void refresh_wt(int l) noexcept;
  std::string layer_key(int l) const;
  std::size_t unpadded_floats() const noexcept;
  void read_header(ByteReader& in, const char (&tag)[9]) const;
  void write_header(ByteWriter& out, const char (&tag)[9]) const;

  std::string name_;
  int count_ = 0;
  Layer layer_[kMaxLayers];
  int tile_start_[kMaxLayers + 1]{};  // prefix sum of dW tiles per layer
  int tile_cols_[kMaxLayers]{};       // column blocks per layer
  std::size_t block_ = 0;
  float* params_ = nullptr;
  float* grads_ = nullptr;
  float* m_ = nullptr;
  float* v_ = nullptr;
  AdamConfig adam_;
  std::int64_t step_ = 0;
};

}  // namespace csro::nn
