// The context-conditioned SAC actor-critic every meta-learner here trains (spec 2, 3.1-3.4, and
// spec 4 steps 4, 7, 10-13): twin Q(s, a, z), V(s, z) with a Polyak target, and a tanh-Gaussian
// policy on [s, z], all with z detached except where a learner asks for the Q nets' input
// gradients (Offline PEARL trains its encoder through them).
//
// A learner composes it: it builds the inputs from its z, then calls the pieces in the spec's
// order. BRAC (rl/brac.hpp) adds to the policy's action gradient between policy_gradient() and
// update_policy(). Every piece allocates nothing; all storage comes from the learner's arena.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/config/schema.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"
#include "engine/rl/losses.hpp"
#include "engine/rl/rl_batch.hpp"
#include "kernels/kernels.hpp"

namespace csro::rl {

// MaxRows: the largest RL batch (tasks x transitions per task); H: the hidden width (256, spec 2).
template <int S, int A, int L, int H, int MaxRows>
class SacBackbone {
 public:
  static constexpr float kLogStdMin = -20.0f, kLogStdMax = 0.0f;  // spec 2 (CSRO clamps at 0)
  using Policy = nn::Mlp<kernels::Act::identity, S + L, H, H, H, 2 * A>;
  using QNet = nn::Mlp<kernels::Act::identity, S + A + L, H, H, H, 1>;
  using VNet = nn::Mlp<kernels::Act::identity, S + L, H, H, H, 1>;
  using Inputs = NetInputs<S, A, L>;

  // A batch of policy samples a~ = tanh(mean + exp(log_std) eps) and their log-probabilities.
  struct PolicySample {
    float *mean, *log_std, *eps, *u, *a, *log_pi;
    std::uint8_t* clamped;  // where the log-std clamp cut (nullptr: not needed, no backward)

    static PolicySample allocate(Arena& arena, std::size_t rows, bool with_clamped,
                                 const char* name) {
      const std::string p(name);
      auto f = [&](std::size_t n, const char* what) {
        return arena.alloc_zeroed<float>(n, p + what);
      };
      return {f(rows * A, ".mean"),
              f(rows * A, ".log_std"),
              f(rows * A, ".eps"),
              f(rows * A, ".u"),
              f(rows * A, ".a"),
              f(rows, ".log_pi"),
              with_clamped ? arena.alloc_zeroed<std::uint8_t>(rows * A, p + ".clamped") : nullptr};
    }
  };

  SacBackbone(Arena& arena, const config::AlgoConfig& cfg)
      : cfg_(cfg),
        policy_(arena, "policy", adam(cfg.policy_lr)),
        q1_(arena, "q1", adam(cfg.qf_lr)),
        q2_(arena, "q2", adam(cfg.qf_lr)),
        v_(arena, "v", adam(cfg.vf_lr)),
        v_target_(arena, "v_target", adam(cfg.vf_lr)),
        policy_tape_(arena, "tape.policy"),
        q1_tape_(arena, "tape.q1"),
        q2_tape_(arena, "tape.q2"),
        q1_new_tape_(arena, "tape.q1_new"),
        q2_new_tape_(arena, "tape.q2_new"),
        v_tape_(arena, "tape.v"),
        v_target_tape_(arena, "tape.v_target", nn::TapeMode::inference),
        act_tape_(arena, "tape.act", nn::TapeMode::inference),
        x_(Inputs::allocate(arena, MaxRows, true, "x")),
        pi_(PolicySample::allocate(arena, MaxRows, true, "pi")),
        g_(Grads::allocate(arena)) {}

  // The policy (output heads U(-1e-3, 1e-3)), Q1, Q2 and V from the init stream, in that order;
  // the target V starts as an exact copy (spec 2).
  void init(Rng& init) {
    policy_.init(init, nn::kPolicyHeadInitBound);
    q1_.init(init);
    q2_.init(init);
    v_.init(init);
    v_target_.copy_params_from(v_);
  }

  const Inputs& inputs() const noexcept { return x_; }
  const PolicySample& sample() const noexcept { return pi_; }
  Policy& policy() noexcept { return policy_; }
  const Policy& policy() const noexcept { return policy_; }

  // Policy on `sz` (rows of [s, sg z]): mean, log-std clamped to [-20, 0], and the reparameterised
  // sample a~ with eps ~ N(0, I) from `noise`; a~ goes into `x`'s [s, a~, z] rows.
  template <int R>
  void sample_actions(ThreadPool& pool, const Inputs& x, int rows,
                      typename Policy::template Tape<R>& tape, const PolicySample& out,
                      Rng& noise) noexcept {
    const float* p = policy_.forward(pool, x.sz, rows, tape);
    for (int k = 0; k < rows; ++k)
      for (int i = 0; i < A; ++i) {
        out.mean[k * A + i] = p[k * 2 * A + i];
        const float raw = p[k * 2 * A + A + i];
        const float c = std::clamp(raw, kLogStdMin, kLogStdMax);
        out.log_std[k * A + i] = c;
        if (out.clamped) out.clamped[k * A + i] = c != raw;
      }
    for (int i = 0; i < rows * A; ++i) out.eps[i] = noise.normal();
    profile::timed(profile::Counter::math, [&] {
      kernels::active().tanh_gaussian_forward(rows, A, out.mean, out.log_std, out.eps, out.u, out.a,
                                              out.log_pi);
    });
    x.set_policy_actions(rows, out.a);
  }
  // the step's own batch (on inputs(), into sample())
  void sample_actions(ThreadPool& pool, int rows, Rng& noise) noexcept {
    sample_actions(pool, x_, rows, policy_tape_, pi_, noise);
  }

  // step 4: Q1, Q2 on the data actions and V on (s, z), each with its tape for the backward; and
  // step 7's V_target(s', z) (no step before q_targets() changes V_target or the inputs). Four
  // independent nets: on 2 threads each runs whole on one thread (ThreadPool::fork).
  void critics_forward(ThreadPool& pool, int rows) noexcept {
    pool.fork([&](ThreadPool& p) { q1_data_ = q1_.forward(p, x_.saz, rows, q1_tape_); },
              [&](ThreadPool& p) { q2_data_ = q2_.forward(p, x_.saz, rows, q2_tape_); },
              [&](ThreadPool& p) { v_data_ = v_.forward(p, x_.sz, rows, v_tape_); },
              [&](ThreadPool& p) {
                v_target_data_ = v_target_.forward(p, x_.next_z, rows, v_target_tape_);
              });
  }

  // step 7: y = reward_scale r + (1 - done) discount V_target(s', z), no gradient
  void q_targets(int rows, const RlBatch& batch) noexcept {
    losses::q_target(rows, batch.rew, batch.done, v_target_data_,
                     static_cast<float>(cfg_.reward_scale), static_cast<float>(cfg_.discount),
                     g_.y);
  }

  // step 10: one Adam step on each Q net on (Q - y)^2. With input_gradients, the Q nets' input
  // gradients (rows x (S + A + L)) are kept in q_input_gradients() for a learner that trains its
  // encoder through z.
  float update_q(ThreadPool& pool, int rows, bool input_gradients) noexcept {
    const float loss = losses::twin_q(rows, q1_data_, q2_data_, g_.y, g_.q1, g_.q2);
    auto step = [](QNet& q, auto& tape, const float* dy, float* dx) {
      return [&q, &tape, dy, dx](ThreadPool& p) {
        q.zero_grad();
        q.backward_step(p, tape, dy, dx);
      };
    };
    pool.fork(step(q1_, q1_tape_, g_.q1, input_gradients ? g_.x1 : nullptr),
              step(q2_, q2_tape_, g_.q2, input_gradients ? g_.x2 : nullptr));
    return loss;
  }
  // After update_q(.., true): dL_Q/dz_t[d], the Q nets' input gradients in z's columns summed
  // over task t's B rows (in double, row order), for a learner that trains z's source through Q.
  double z_gradient(int t, int d, int B) const noexcept {
    constexpr int W = S + A + L;
    double g = 0.0;
    for (int b = 0; b < B; ++b) {
      const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(t) * B + b;
      g += static_cast<double>(g_.x1[k * W + S + A + d]) + g_.x2[k * W + S + A + d];
    }
    return g;
  }

  // steps 11-12: min Q on the new actions with the updated critics, the V step towards
  // min Q - log pi, and the Polyak target. Returns the V loss.
  float update_v(ThreadPool& pool, int rows) noexcept {
    pool.fork([&](ThreadPool& p) { q1_new_ = q1_.forward(p, x_.sanz, rows, q1_new_tape_); },
              [&](ThreadPool& p) { q2_new_ = q2_.forward(p, x_.sanz, rows, q2_new_tape_); });
    const float loss =
        losses::value(rows, v_data_, q1_new_, q2_new_, pi_.log_pi, cfg_.max_entropy, g_.v);
    v_.zero_grad();
    v_.backward_step(pool, v_tape_, g_.v, nullptr);
    v_target_.polyak_update(pool, v_, cfg_.soft_target_tau);
    return loss;
  }

  // step 13, first half: the policy loss (log pi - min Q(s, a~) and the mean / log-std
  // regularisers) and its gradient with respect to a~ (rows x A), to which BRAC adds its term.
  float policy_gradient(ThreadPool& pool, int rows) noexcept {
    const float loss = losses::policy(rows, A, pi_.log_pi, q1_new_, q2_new_, pi_.mean, pi_.log_std,
                                      static_cast<float>(cfg_.policy_mean_reg_weight),
                                      static_cast<float>(cfg_.policy_std_reg_weight), g_.log_pi,
                                      g_.q1, g_.q2, g_.reg_mean, g_.reg_log_std);
    // the regulariser gradients were written into reg_*; the tanh-Gaussian backward writes the rest
    pool.fork([&](ThreadPool& p) { q1_.backward_input(p, q1_new_tape_, g_.q1, g_.x1); },
              [&](ThreadPool& p) { q2_.backward_input(p, q2_new_tape_, g_.q2, g_.x2); });
    for (int k = 0; k < rows; ++k)
      for (int i = 0; i < A; ++i) {
        const std::ptrdiff_t col = static_cast<std::ptrdiff_t>(k) * (S + A + L) + S + i;
        g_.a[k * A + i] = g_.x1[col] + g_.x2[col];
      }
    return loss;
  }
  float* policy_action_gradient() noexcept { return g_.a; }

  // step 13, second half: through the tanh-Gaussian into [d mean | d log-std] (none through a
  // clamped log-std), then the policy's Adam step.
  void update_policy(ThreadPool& pool, int rows) noexcept {
    profile::timed(profile::Counter::math, [&] {
      kernels::active().tanh_gaussian_backward(rows, A, pi_.log_std, pi_.eps, pi_.a, g_.a,
                                               g_.log_pi, g_.mean, g_.log_std);
    });
    for (int k = 0; k < rows; ++k)
      for (int i = 0; i < A; ++i) {
        const int e = k * A + i;
        g_.policy_out[k * 2 * A + i] = g_.mean[e] + g_.reg_mean[e];
        g_.policy_out[k * 2 * A + A + i] =
            pi_.clamped[e] ? 0.0f : g_.log_std[e] + g_.reg_log_std[e];
      }
    std::fill(g_.reg_mean, g_.reg_mean + static_cast<std::ptrdiff_t>(rows) * A, 0.0f);
    std::fill(g_.reg_log_std, g_.reg_log_std + static_cast<std::ptrdiff_t>(rows) * A, 0.0f);
    policy_.zero_grad();
    policy_.backward_step(pool, policy_tape_, g_.policy_out, nullptr);
  }

  // The step's means of Q1(s, a_b), V(s, z), log pi, the policy mean and log-std.
  struct Summary {
    float q_mean, v_mean, log_pi_mean, policy_mean, policy_log_std;
  };
  Summary summarize(int rows) const noexcept {
    double q = 0, vv = 0, lp = 0, m = 0, ls = 0;
    for (int k = 0; k < rows; ++k) {
      q += q1_data_[k];
      vv += v_data_[k];
      lp += pi_.log_pi[k];
    }
    for (int i = 0; i < rows * A; ++i) {
      m += pi_.mean[i];
      ls += pi_.log_std[i];
    }
    return {static_cast<float>(q / rows), static_cast<float>(vv / rows),
            static_cast<float>(lp / rows), static_cast<float>(m / (rows * A)),
            static_cast<float>(ls / (rows * A))};
  }

  // The agent at meta-test time: a = tanh(mean) (deterministic) or a tanh-Gaussian sample.
  void act(ThreadPool& pool, const float* obs, const float* z, bool deterministic, Rng& rng,
           float* action) noexcept {
    float x[S + L];
    std::memcpy(x, obs, sizeof(float) * S);
    std::memcpy(x + S, z, sizeof(float) * L);
    const float* out = policy_.forward(pool, x, 1, act_tape_);
    if (deterministic) {
      const profile::Scope timed(profile::Counter::math);
      kernels::active().tanh(A, out, action);
      return;
    }
    float ls[A], eps[A], u[A], logp;
    for (int i = 0; i < A; ++i) {
      ls[i] = std::clamp(out[A + i], kLogStdMin, kLogStdMax);
      eps[i] = rng.normal();
    }
    const profile::Scope timed(profile::Counter::math);
    kernels::active().tanh_gaussian_forward(1, A, out, ls, eps, u, action, &logp);
  }

  // Checkpoint sections policy, q1, q2, v (parameters and Adam moments) and v_target.params.
  template <class Put>
  void save_state(Put&& put) const {
    put_net(put, "policy", policy_);
    put_net(put, "q1", q1_);
    put_net(put, "q2", q2_);
    put_net(put, "v", v_);
    std::vector<std::byte> vt;
    v_target_.save_params(vt);
    put("v_target.params", vt);
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    get_net(get, "policy", policy_, source);
    get_net(get, "q1", q1_, source);
    get_net(get, "q2", q2_, source);
    get_net(get, "v", v_, source);
    v_target_.load_params(get("v_target.params"), source);
  }

  static nn::AdamConfig adam(double lr) {
    nn::AdamConfig c;
    c.lr = lr;
    return c;
  }
  // a net's checkpoint sections: <name>.params and <name>.adam
  template <class Put, class Net>
  static void put_net(Put& put, const std::string& name, const Net& net) {
    std::vector<std::byte> p, o;
    net.save_params(p);
    net.save_optimizer(o);
    put(name + ".params", p);
    put(name + ".adam", o);
  }
  template <class Get, class Net>
  static void get_net(Get& get, const std::string& name, Net& net, const std::string& source) {
    net.load_params(get(name + ".params"), source);
    net.load_optimizer(get(name + ".adam"), source);
  }

 private:
  // the step's gradients and targets, one row per RL-batch row
  struct Grads {
    float *y, *q1, *q2, *v, *log_pi, *x1, *x2, *a, *mean, *log_std, *reg_mean, *reg_log_std,
        *policy_out;
    static Grads allocate(Arena& arena) {
      constexpr std::size_t rows = MaxRows;
      auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
      return {f(rows, "q.target"),
              f(rows, "grad.q1"),
              f(rows, "grad.q2"),
              f(rows, "grad.v"),
              f(rows, "grad.log_pi"),
              f(rows * (S + A + L), "grad.x1"),
              f(rows * (S + A + L), "grad.x2"),
              f(rows * A, "grad.a"),
              f(rows * A, "grad.mean"),
              f(rows * A, "grad.log_std"),
              f(rows * A, "grad.reg_mean"),
              f(rows * A, "grad.reg_log_std"),
              f(rows * 2 * A, "grad.policy_out")};
    }
  };

  config::AlgoConfig cfg_;
  Policy policy_;
  QNet q1_, q2_;
  VNet v_, v_target_;
  typename Policy::template Tape<MaxRows> policy_tape_;
  typename QNet::template Tape<MaxRows> q1_tape_, q2_tape_, q1_new_tape_, q2_new_tape_;
  typename VNet::template Tape<MaxRows> v_tape_, v_target_tape_;
  typename Policy::template Tape<1> act_tape_;
  Inputs x_;
  PolicySample pi_;
  Grads g_;
  // this step's forward outputs (they live in the tapes)
  const float *q1_data_ = nullptr, *q2_data_ = nullptr, *v_data_ = nullptr,
              *v_target_data_ = nullptr;
  const float *q1_new_ = nullptr, *q2_new_ = nullptr;
};

}  // namespace csro::rl
