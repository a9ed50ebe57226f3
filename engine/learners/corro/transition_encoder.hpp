// CORRO's stage 2 (../shared/spec/baselines.md 4.1, 4.3): a per-transition encoder
// E([s, a, r, s']) -> H -> H (ReLU) -> L, L2-normalised, trained by InfoNCE: a query and a key
// from one task against negatives that share the query's (s, a). All embeddings come from the
// same encoder, with gradient (no momentum encoder). Frozen afterwards (stage 3 and meta-test).
#pragma once

#include <cstddef>

#include "engine/core/thread_pool.hpp"
#include "engine/learners/corro/corro_losses.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"

namespace csro::learners {

// MaxTrainRows: the largest InfoNCE batch b (2 + M); MaxRows: the largest frozen encoding.
template <int In, int H, int L, int MaxTrainRows, int MaxRows>
class TransitionEncoder {
 public:
  using Net = nn::Mlp<kernels::Act::identity, In, H, H, L>;
  static constexpr int kMaxRows = MaxRows;

  TransitionEncoder(Arena& arena, const nn::AdamConfig& adam)
      : net_(arena, "transition_encoder", adam),
        tape_(arena, "tape.transition_encoder"),
        frozen_tape_(arena, "tape.transition_encoder.frozen", nn::TapeMode::inference) {
    auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
    y_ = f(std::size_t{MaxTrainRows} * L, "nce.y");
    norms_ = f(MaxTrainRows, "nce.norms");
    grad_y_ = f(std::size_t{MaxTrainRows} * L, "nce.grad_y");
    grad_out_ = f(std::size_t{MaxTrainRows} * L, "nce.grad_out");
    frozen_ = f(std::size_t{MaxRows} * L, "encoded");
    frozen_norms_ = f(MaxRows, "encoded.norms");
  }

  Net& net() noexcept { return net_; }
  const Net& net() const noexcept { return net_; }

  // One Adam step on L_NCE. x holds b queries, then their b keys, then b * m negatives
  // (query-major), each a [s, a, r, s'] row. Returns L_NCE.
  float update(ThreadPool& pool, const float* x, int b, int m, float tau) noexcept {
    const int rows = b * (2 + m);
    const float* out = net_.forward(pool, x, rows, tape_);
    losses::l2_normalize(rows, L, out, y_, norms_);
    const std::ptrdiff_t keys = static_cast<std::ptrdiff_t>(b) * L, negs = 2 * keys;
    const float loss = losses::info_nce(b, m, L, y_, y_ + keys, y_ + negs, tau, grad_y_,
                                        grad_y_ + keys, grad_y_ + negs);
    losses::l2_normalize_backward(rows, L, y_, norms_, grad_y_, grad_out_);
    net_.zero_grad();
    net_.backward(pool, tape_, grad_out_, nullptr);
    net_.adam_step(pool);
    return loss;
  }

  // The frozen embeddings of `rows` rows (at most MaxRows), valid until the next call.
  const float* encode(ThreadPool& pool, const float* x, int rows) noexcept {
    const float* out = net_.forward(pool, x, rows, frozen_tape_);
    losses::l2_normalize(rows, L, out, frozen_, frozen_norms_);
    return frozen_;
  }

 private:
  Net net_;
  typename Net::template Tape<MaxTrainRows> tape_;
  typename Net::template Tape<MaxRows> frozen_tape_;
  float *y_, *norms_, *grad_y_, *grad_out_, *frozen_, *frozen_norms_;
};

}  // namespace csro::learners
