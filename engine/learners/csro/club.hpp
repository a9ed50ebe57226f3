// CSRO's min-MI piece (spec 3.7, 3.8): the variational net q_psi(e | s, a) (s, a -> 200 -> 200
// -> 200 -> 2L, tanh output: a Gaussian's mean and log-variance), fitted to sg(e) by L_VD, then
// frozen while the CLUB upper bound L_minMI of I(e; (s, a)) trains the encoder.
#pragma once

#include <cstddef>

#include "engine/core/thread_pool.hpp"
#include "engine/learners/csro/mi_losses.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"

namespace csro::learners {

template <class D>
class Club {
 public:
  static constexpr int L = D::L;
  using Net = nn::Mlp<kernels::Act::tanh, D::kClubIn, D::EH, D::EH, D::EH, 2 * L>;

  Club(Arena& arena, const nn::AdamConfig& adam)
      : net_(arena, "club", adam), tape_(arena, "tape.club") {
    constexpr std::size_t ctx = D::kMaxCtxRows;
    auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
    mu_ = f(ctx * L, "club.mu");
    var_ = f(ctx * L, "club.var");
    scratch_ = f(ctx * 2 * L, "club.scratch");
    grad_head_ = f(ctx * 2 * L, "club.grad_head");
  }

  Net& net() noexcept { return net_; }
  const Net& net() const noexcept { return net_; }

  // step 8: one Adam step of q_psi on L_VD against sg(e) (rows x L), from the (s, a) rows
  float fit(ThreadPool& pool, const float* sa, const float* e, int rows, float weight) noexcept {
    const float* head = net_.forward(pool, sa, rows, tape_);
    net_.zero_grad();
    const float loss =
        losses::variational_fit(rows, L, e, head, weight, mu_, var_, scratch_, grad_head_);
    net_.backward_step(pool, tape_, grad_head_, nullptr);
    return loss;
  }

  // step 9: L_minMI with the updated, frozen q_psi, its negative pairs inside each task or
  // across the meta-batch (algo.club_negatives); writes dL/de (T*N x L) into grad_e
  float upper_bound(ThreadPool& pool, const float* sa, const float* e, int T, int N, float weight,
                    losses::ClubNegatives negatives, float* grad_e) noexcept {
    const float* head = net_.forward(pool, sa, T * N, tape_);
    losses::club_gaussian(T * N, L, head, mu_, var_);
    return losses::club_upper_bound(T, N, L, e, mu_, var_, weight, grad_e, negatives);
  }

 private:
  Net net_;
  typename Net::template Tape<D::kMaxCtxRows> tape_;
  float *mu_, *var_, *scratch_, *grad_head_;
};

}  // namespace csro::learners
