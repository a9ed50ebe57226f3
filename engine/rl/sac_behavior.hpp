// SacAgent<S, A, H>: the per-task behaviour policy of the data collection (spec 7.1), following
// Yarats' pytorch_sac (agent/sac.py, actor.py, critic.py):
//
//   actor    obs -> H -> H -> 2A (ReLU), columns [0, A) the mean, [A, 2A) x with
//            log_std = log_std_min + 0.5 (log_std_max - log_std_min) (tanh(x) + 1)
//   policy   a = tanh(u), u = mean + exp(log_std) eps (rsample), eps ~ N(0, 1)
//   critics  Q1, Q2: [obs, act] -> H -> H -> 1, target copies moved by Polyak averaging
//   alpha    exp(log_alpha), log_alpha starts at log(init_temperature), learned towards the
//            target entropy target_entropy_per_dim * A
//
// One update(step), in pytorch_sac's order (SACAgent.update):
//   critic:  a' ~ pi(s'),  y = r + not_done * discount * (min(Qt1, Qt2)(s', a') - alpha logp(a'))
//            L = mse(Q1(s, a), y) + mse(Q2(s, a), y), one Adam step on each critic
//   if step % actor_update_every == 0 (with the critics just updated):
//            a~ ~ pi(s),  L_pi = mean(alpha logp(a~) - min(Q1, Q2)(s, a~))  (Adam on the actor)
//            L_alpha = mean(alpha (-logp(a~) - target_entropy)), gradient on log_alpha (Adam)
//   if step % critic_target_update_every == 0: Qt <- (1 - tau) Qt + tau Q
// not_done is the replay's not_done_no_max: 1 at time-limit ends (spec 7.1). alpha is detached
// wherever it multiplies a network term, as in the reference.
//
// The log-probability is the kernels' tanh-Gaussian form (rlkit): log N(u) - log(1 - a^2 + 1e-6)
// summed over action dimensions, not pytorch_sac's exact 2 (log 2 - u - softplus(-2u)). The two
// differ by at most about 1e-6 / (1 - a^2) per dimension, and sharing the kernel keeps the SIMD
// variants bit-identical. min(Q1, Q2) splits its gradient evenly on ties, as torch.min does.
//
// Init (pytorch_sac utils.weight_init): orthogonal weights (torch.nn.init.orthogonal_, gain 1:
// QR of a Gaussian matrix, columns signed by diag R), zero biases; actor first, then Q1 and Q2,
// each layer in order, from one Rng stream; the targets start as copies.
//
// Memory: one arena sized at construction holds the five nets, their tapes for `batch` rows and
// every work buffer; act() and update() allocate nothing. Each agent runs its nets on its own
// ThreadPool(1), so many agents run side by side on an outer pool (collect/collect.hpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "engine/config/schema.hpp"
#include "engine/core/error.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/adam.hpp"
#include "engine/nn/mlp.hpp"
#include "engine/nn/train_step.hpp"
#include "kernels/kernels.hpp"

namespace csro::rl {

// The hidden widths compiled into the collection (collect.hidden_size), and the layer count.
inline constexpr int kSacHiddenWidths[] = {256, 1024};
inline constexpr int kSacHiddenLayers = 2;

// Throws csro::Error naming collect.hidden_size / collect.hidden_layers when the config asks for
// a shape that is not compiled.
void check_sac_shape(const config::CollectConfig& c);

// torch.nn.init.orthogonal_ (gain 1) on every layer of `net`, zero biases. For each layer the
// torch-shaped weight (out x in) is drawn row by row from rng.normal(), factored by Eigen's
// HouseholderQR in double (of it, or of its transpose when out < in), Q's columns are multiplied
// by sign(diag R), and the result is stored transposed (our W is in x out).
void orthogonal_init(nn::MlpCore& net, Rng& rng);

// FLOPs of the dense layers of an Mlp over `rows` rows, 2 rows in out per layer gemm:
//   forward         the forward pass
//   train           forward + backward(dx = nullptr): dW of every layer, dX of all but the first
//   input_gradient  forward + backward_input: dX of every layer
enum class Pass : std::uint8_t { forward, train, input_gradient };
double dense_flops(std::span<const nn::LayerShape> shapes, int rows, Pass pass) noexcept;

// Scalar-valued results of one update (losses before the step, as pytorch_sac logs them).
struct SacUpdateStats {
  float critic_loss = 0.0f;
  float actor_loss = 0.0f;  // 0 when the actor was not updated this step
  float alpha_loss = 0.0f;
  float alpha = 0.0f;    // the temperature used in this update
  float entropy = 0.0f;  // -mean logp of the actor's sample
  bool actor_updated = false;
  bool target_updated = false;
};

// The minibatch update() reads (agent-owned, row-major, `rows` rows): fill it first, e.g. with
// collect::ReplayBuffer::sample.
struct SacBatch {
  float* obs = nullptr;       // rows x S
  float* act = nullptr;       // rows x A
  float* reward = nullptr;    // rows
  float* next_obs = nullptr;  // rows x S
  float* not_done = nullptr;  // rows, not_done_no_max
  int rows = 0;
};

template <int S, int A, int H>
class SacAgent {
  static_assert(S > 0 && A > 0 && H > 0);

 public:
  static constexpr int kObsDim = S;
  static constexpr int kActDim = A;
  static constexpr int kHidden = H;
  using Actor = nn::Mlp<nn::Act::identity, S, H, H, 2 * A>;
  using Critic = nn::Mlp<nn::Act::identity, S + A, H, H, 1>;
  using Obs = Eigen::Matrix<float, S, 1>;
  using Action = Eigen::Matrix<float, A, 1>;

  // Streams: (seed, "collect.init", stream) for the weights, (seed, "collect.update", stream) for
  // the rsample noise of update(). The width is H: c.hidden_size and c.hidden_layers are not
  // read here (check_sac_shape picks H from them).
  SacAgent(const config::CollectConfig& c, std::uint64_t seed, std::uint64_t stream)
      : batch_rows_(c.batch_size),
        adam_{c.lr, c.adam_betas.at(0), c.adam_betas.at(1), 1e-8},
        arena_("sac", arena_bytes(c.batch_size)),
        s_(arena_, batch_rows_, adam_),
        noise_(seed, "collect.update", stream),
        discount_(static_cast<float>(c.discount)),
        tau_(c.critic_tau),
        target_entropy_(static_cast<float>(c.target_entropy_per_dim * A)),
        ls_min_(static_cast<float>(c.log_std_min)),
        ls_half_(static_cast<float>(0.5 * (c.log_std_max - c.log_std_min))),
        actor_every_(c.actor_update_every),
        target_every_(c.critic_target_update_every),
        log_alpha_(static_cast<float>(std::log(c.init_temperature))) {
    Rng init(seed, "collect.init", stream);
    orthogonal_init(s_.actor.core(), init);
    orthogonal_init(s_.q1.core(), init);
    orthogonal_init(s_.q2.core(), init);
    s_.q1_target.copy_params_from(s_.q1);
    s_.q2_target.copy_params_from(s_.q2);
  }
  SacAgent(const SacAgent&) = delete;
  SacAgent& operator=(const SacAgent&) = delete;

  // Arena bytes for a batch of `batch` rows: a dry run of Storage's allocations.
  static std::size_t arena_bytes(int batch) {
    return Arena::measure("sac", [&](Arena& a) { Storage st(a, batch, nn::AdamConfig{}); });
  }

  // The policy's action for one observation: tanh(mean) when !sample, else a tanh-Gaussian
  // sample with eps from `rng` (A normals). Clamped to [-1, 1]. No allocation.
  Action act(const Obs& obs, bool sample, Rng& rng) noexcept {
    s_.actor.core().forward(pool_, obs.data(), 1, s_.act_tape);
    const float* out = s_.act_tape.y[Actor::kLayers - 1];
    const kernels::KernelTable& k = kernels::active();
    float* mean = s_.one;
    float* ls = s_.one + A;
    float* eps = s_.one + 2 * A;
    float* u = s_.one + 3 * A;
    float* a = s_.one + 4 * A;
    for (int d = 0; d < A; ++d) mean[d] = out[d];
    if (!sample) {
      profile::timed(profile::Counter::math, [&] { k.tanh(A, mean, a); });
    } else {
      log_std_map(1, out, ls, u);  // u: scratch for tanh(x)
      for (int d = 0; d < A; ++d) eps[d] = rng.normal();
      float logp = 0.0f;
      profile::timed(profile::Counter::math,
                     [&] { k.tanh_gaussian_forward(1, A, mean, ls, eps, u, a, &logp); });
    }
    Action r;
    for (int d = 0; d < A; ++d) r[d] = a[d] < -1.0f ? -1.0f : (a[d] > 1.0f ? 1.0f : a[d]);
    return r;
  }

  // The buffers update() reads; fill rows [0, batch().rows) before each update.
  SacBatch& batch() noexcept { return s_.batch; }

  // One SAC update on batch() at env step `step`, rsample noise from the agent's stream.
  SacUpdateStats update(std::int64_t step) noexcept {
    const std::size_t n = static_cast<std::size_t>(batch_rows_) * A;
    for (std::size_t i = 0; i < n; ++i) s_.eps_next[i] = noise_.normal();
    const bool actor_step = step % actor_every_ == 0;
    if (actor_step)
      for (std::size_t i = 0; i < n; ++i) s_.eps_pi[i] = noise_.normal();
    return update_with_noise(step, s_.eps_next, s_.eps_pi);
  }

  // The same with given noise (rows x A each; eps_pi is read only on actor steps): the seam the
  // loss tests use.
  SacUpdateStats update_with_noise(std::int64_t step, const float* eps_next,
                                   const float* eps_pi) noexcept {
    const kernels::KernelTable& k = kernels::active();
    const int B = batch_rows_;
    const std::size_t b = static_cast<std::size_t>(B);
    SacUpdateStats st;
    const float alpha = alpha_value();
    st.alpha = alpha;

    // ---- critic target: a' ~ pi(s'), y = r + not_done * discount * (min Qt - alpha logp) ----
    policy_sample(s_.batch.next_obs, eps_next);
    concat(s_.batch.next_obs, s_.a);
    s_.q1_target.core().forward(pool_, s_.x_sa, B, s_.q1t_tape);
    s_.q2_target.core().forward(pool_, s_.x_sa, B, s_.q2t_tape);
    const float* t1 = s_.q1t_tape.y[Critic::kLayers - 1];
    const float* t2 = s_.q2t_tape.y[Critic::kLayers - 1];
    for (std::size_t r = 0; r < b; ++r) {
      const float tv = (t1[r] < t2[r] ? t1[r] : t2[r]) - alpha * s_.logp[r];
      s_.target[r] = s_.batch.reward[r] + s_.batch.not_done[r] * discount_ * tv;
    }

    // ---- critic step ----
    concat(s_.batch.obs, s_.batch.act);
    s_.q1.core().forward(pool_, s_.x_sa, B, s_.q1_tape);
    s_.q2.core().forward(pool_, s_.x_sa, B, s_.q2_tape);
    const float* c1 = s_.q1_tape.y[Critic::kLayers - 1];
    const float* c2 = s_.q2_tape.y[Critic::kLayers - 1];
    const float l1 = nn::mse_loss_grad(b, c1, s_.target, s_.dq1);
    const float l2 = nn::mse_loss_grad(b, c2, s_.target, s_.dq2);
    st.critic_loss = l1 + l2;
    s_.q1.zero_grad();
    s_.q1.core().backward_step(pool_, s_.q1_tape, s_.dq1, nullptr);
    s_.q2.zero_grad();
    s_.q2.core().backward_step(pool_, s_.q2_tape, s_.dq2, nullptr);

    // ---- actor and temperature ----
    if (step % actor_every_ == 0) {
      st.actor_updated = true;
      policy_sample(s_.batch.obs, eps_pi);
      concat(s_.batch.obs, s_.a);
      s_.q1.core().forward(pool_, s_.x_sa, B, s_.q1_tape);
      s_.q2.core().forward(pool_, s_.x_sa, B, s_.q2_tape);
      const float* p1 = s_.q1_tape.y[Critic::kLayers - 1];
      const float* p2 = s_.q2_tape.y[Critic::kLayers - 1];
      const float inv_b = static_cast<float>(1.0 / static_cast<double>(B));
      const float g_logp = alpha * inv_b;
      double loss = 0.0, logp_sum = 0.0;
      for (std::size_t r = 0; r < b; ++r) {
        const float qmin = p1[r] < p2[r] ? p1[r] : p2[r];
        loss += static_cast<double>(alpha * s_.logp[r] - qmin);
        logp_sum += s_.logp[r];
        // torch.min: the whole gradient to the smaller one, half to each on a tie
        const float g = -inv_b;
        s_.dq1[r] = p1[r] < p2[r] ? g : (p1[r] == p2[r] ? 0.5f * g : 0.0f);
        s_.dq2[r] = p2[r] < p1[r] ? g : (p1[r] == p2[r] ? 0.5f * g : 0.0f);
        s_.grad_logp[r] = g_logp;
      }
      st.actor_loss = static_cast<float>(loss / static_cast<double>(B));
      st.entropy = static_cast<float>(-logp_sum / static_cast<double>(B));
      s_.q1.core().backward_input(pool_, s_.q1_tape, s_.dq1, s_.dx1);
      s_.q2.core().backward_input(pool_, s_.q2_tape, s_.dq2, s_.dx2);
      for (std::size_t r = 0; r < b; ++r)
        for (int d = 0; d < A; ++d)
          s_.grad_a[r * A + d] = s_.dx1[r * (S + A) + S + d] + s_.dx2[r * (S + A) + S + d];
      profile::timed(profile::Counter::math, [&] {
        k.tanh_gaussian_backward(B, A, s_.log_std, eps_pi, s_.a, s_.grad_a, s_.grad_logp,
                                 s_.grad_mean, s_.grad_ls);
      });
      // back through log_std = min + half (tanh(x) + 1): d/dx = half (1 - tanh^2)
      for (std::size_t r = 0; r < b; ++r)
        for (int d = 0; d < A; ++d) {
          const std::size_t i = r * A + d;
          const float t = s_.tanh_ls[i];
          s_.d_out[r * 2 * A + d] = s_.grad_mean[i];
          s_.d_out[r * 2 * A + A + d] = s_.grad_ls[i] * (ls_half_ * (1.0f - t * t));
        }
      s_.actor.zero_grad();
      s_.actor.core().backward_step(pool_, s_.actor_tape, s_.d_out, nullptr);

      // alpha loss = mean(alpha (-logp - target_entropy)); d/dlog_alpha = alpha * mean(...)
      double c_sum = 0.0;
      for (std::size_t r = 0; r < b; ++r)
        c_sum += static_cast<double>(-s_.logp[r] - target_entropy_);
      const float c_mean = static_cast<float>(c_sum / static_cast<double>(B));
      st.alpha_loss = alpha * c_mean;
      float grad = c_mean * alpha;
      ++alpha_steps_;
      profile::timed(profile::Counter::adam, [&] {
        k.adam(1, &log_alpha_, &grad, &alpha_m_, &alpha_v_, nn::adam_args(adam_, alpha_steps_));
      });
    }

    if (step % target_every_ == 0) {
      st.target_updated = true;
      s_.q1_target.polyak_update(pool_, s_.q1, tau_);
      s_.q2_target.polyak_update(pool_, s_.q2, tau_);
    }
    return st;
  }

  // Dense-layer FLOPs of one update with or without the actor step (elementwise work left out).
  double update_flops(bool actor_step) const noexcept {
    const int B = batch_rows_;
    double f = dense_flops(Actor::kShapes, B, Pass::forward);  // pi(s')
    f += 2 * dense_flops(Critic::kShapes, B, Pass::forward);   // Qt1, Qt2
    f += 2 * dense_flops(Critic::kShapes, B, Pass::train);     // Q1, Q2 step
    if (actor_step) {
      f += dense_flops(Actor::kShapes, B, Pass::train);                // pi(s) step
      f += 2 * dense_flops(Critic::kShapes, B, Pass::input_gradient);  // dQ/da at a~
    }
    return f;
  }

  float alpha() const noexcept { return std::exp(log_alpha_); }
  float log_alpha() const noexcept { return log_alpha_; }
  float target_entropy() const noexcept { return target_entropy_; }
  int batch_rows() const noexcept { return batch_rows_; }
  Actor& actor() noexcept { return s_.actor; }
  Critic& q1() noexcept { return s_.q1; }
  Critic& q2() noexcept { return s_.q2; }
  Critic& q1_target() noexcept { return s_.q1_target; }
  Critic& q2_target() noexcept { return s_.q2_target; }
  const Arena& arena() const noexcept { return arena_; }

  // Behaviour checkpoint sections: "sac.meta" (i32 S, A, H; f32 log_alpha), "actor",
  // "critic.q1", "critic.q2" (Mlp::save_params images).
  void save(CheckpointWriter& w) const {
    SectionWriter meta;
    meta.put<std::int32_t>(S);
    meta.put<std::int32_t>(A);
    meta.put<std::int32_t>(H);
    meta.put<float>(log_alpha_);
    w.add("sac.meta", meta);
    std::vector<std::byte> bytes;
    s_.actor.save_params(bytes);
    w.add("actor", bytes);
    bytes.clear();
    s_.q1.save_params(bytes);
    w.add("critic.q1", bytes);
    bytes.clear();
    s_.q2.save_params(bytes);
    w.add("critic.q2", bytes);
  }
  // Loads what save() wrote (the targets become copies of the critics); throws csro::Error
  // naming the checkpoint on any mismatch.
  void load(const Checkpoint& c) {
    c.require({"sac.meta", "actor", "critic.q1", "critic.q2"});
    SectionReader meta = c.reader("sac.meta");
    const std::int32_t s = meta.get<std::int32_t>(), a = meta.get<std::int32_t>(),
                       h = meta.get<std::int32_t>();
    const float la = meta.get<float>();
    meta.finish();
    if (s != S || a != A || h != H) {
      ErrorInfo info;
      info.file = c.origin();
      info.key = "sac.meta";
      info.expected =
          "obs/act/hidden " + std::to_string(S) + "/" + std::to_string(A) + "/" + std::to_string(H);
      info.found = std::to_string(s) + "/" + std::to_string(a) + "/" + std::to_string(h);
      throw Error(info);
    }
    s_.actor.load_params(c.section("actor"), c.origin());
    s_.q1.load_params(c.section("critic.q1"), c.origin());
    s_.q2.load_params(c.section("critic.q2"), c.origin());
    s_.q1_target.copy_params_from(s_.q1);
    s_.q2_target.copy_params_from(s_.q2);
    log_alpha_ = la;
  }

 private:
  float alpha_value() const noexcept {
    float out = 0.0f;
    const profile::Scope timed(profile::Counter::math);
    kernels::active().exp(1, &log_alpha_, &out);
    return out;
  }

  // actor output rows x 2A -> log_std (rows x A); tanh(x) kept in tanh_out for the backward
  void log_std_map(int rows, const float* out, float* ls, float* tanh_out) const noexcept {
    const kernels::KernelTable& k = kernels::active();
    const profile::Scope timed(profile::Counter::math);  // one call for all rows: A is tiny
    for (int r = 0; r < rows; ++r) {
      k.tanh(A, out + static_cast<std::size_t>(r) * 2 * A + A, tanh_out + r * A);
      for (int d = 0; d < A; ++d) {
        const std::size_t i = static_cast<std::size_t>(r) * A + d;
        ls[i] = ls_min_ + ls_half_ * (tanh_out[i] + 1.0f);
      }
    }
  }

  // actor forward on obs (batch rows, on s_.actor_tape), then the tanh-Gaussian sample with eps:
  // fills s_.mean, s_.tanh_ls, s_.log_std, s_.u, s_.a, s_.logp.
  void policy_sample(const float* obs, const float* eps) noexcept {
    const int B = batch_rows_;
    s_.actor.core().forward(pool_, obs, B, s_.actor_tape);
    const float* out = s_.actor_tape.y[Actor::kLayers - 1];
    for (int r = 0; r < B; ++r)
      for (int d = 0; d < A; ++d)
        s_.mean[static_cast<std::size_t>(r) * A + d] = out[static_cast<std::size_t>(r) * 2 * A + d];
    log_std_map(B, out, s_.log_std, s_.tanh_ls);
    const profile::Scope timed(profile::Counter::math);
    kernels::active().tanh_gaussian_forward(B, A, s_.mean, s_.log_std, eps, s_.u, s_.a, s_.logp);
  }

  // s_.x_sa = [obs, act] row by row
  void concat(const float* obs, const float* act) noexcept {
    for (std::size_t r = 0; r < static_cast<std::size_t>(batch_rows_); ++r) {
      float* x = s_.x_sa + r * (S + A);
      for (int i = 0; i < S; ++i) x[i] = obs[r * S + i];
      for (int i = 0; i < A; ++i) x[S + i] = act[r * A + i];
    }
  }

  // Everything on the arena, in one place so the arena's size is a dry run of this constructor.
  struct Storage {
    Storage(Arena& arena, int rows, const nn::AdamConfig& adam)
        : actor(arena, "actor", adam),
          q1(arena, "q1", adam),
          q2(arena, "q2", adam),
          q1_target(arena, "q1_target", adam),
          q2_target(arena, "q2_target", adam),
          actor_tape(arena, "actor.tape", Actor::kShapes, rows, nn::TapeMode::train),
          act_tape(arena, "actor.act_tape", Actor::kShapes, 1, nn::TapeMode::inference),
          q1_tape(arena, "q1.tape", Critic::kShapes, rows, nn::TapeMode::train),
          q2_tape(arena, "q2.tape", Critic::kShapes, rows, nn::TapeMode::train),
          q1t_tape(arena, "q1_target.tape", Critic::kShapes, rows, nn::TapeMode::inference),
          q2t_tape(arena, "q2_target.tape", Critic::kShapes, rows, nn::TapeMode::inference) {
      const std::size_t b = static_cast<std::size_t>(rows);
      auto buf = [&](std::size_t n, const char* what) {
        return arena.alloc_zeroed<float>(n, what);
      };
      batch.obs = buf(b * S, "batch.obs");
      batch.act = buf(b * A, "batch.act");
      batch.reward = buf(b, "batch.reward");
      batch.next_obs = buf(b * S, "batch.next_obs");
      batch.not_done = buf(b, "batch.not_done");
      batch.rows = rows;
      x_sa = buf(b * (S + A), "x_sa");
      eps_next = buf(b * A, "eps_next");
      eps_pi = buf(b * A, "eps_pi");
      mean = buf(b * A, "mean");
      tanh_ls = buf(b * A, "tanh_ls");
      log_std = buf(b * A, "log_std");
      u = buf(b * A, "u");
      a = buf(b * A, "a");
      logp = buf(b, "logp");
      target = buf(b, "target");
      dq1 = buf(b, "dq1");
      dq2 = buf(b, "dq2");
      dx1 = buf(b * (S + A), "dx1");
      dx2 = buf(b * (S + A), "dx2");
      grad_a = buf(b * A, "grad_a");
      grad_logp = buf(b, "grad_logp");
      grad_mean = buf(b * A, "grad_mean");
      grad_ls = buf(b * A, "grad_ls");
      d_out = buf(b * 2 * A, "d_actor_out");
      one = buf(4 * A + 2 * A, "act_scratch");
    }
    Actor actor;
    Critic q1, q2, q1_target, q2_target;
    nn::TapeCore actor_tape, act_tape, q1_tape, q2_tape, q1t_tape, q2t_tape;
    SacBatch batch;
    float *x_sa, *eps_next, *eps_pi, *mean, *tanh_ls, *log_std, *u, *a, *logp, *target, *dq1, *dq2;
    float *dx1, *dx2, *grad_a, *grad_logp, *grad_mean, *grad_ls, *d_out, *one;
  };

  int batch_rows_;
  nn::AdamConfig adam_;
  Arena arena_;
  ThreadPool pool_{1};
  Storage s_;
  Rng noise_;
  float discount_;
  double tau_;
  float target_entropy_;
  float ls_min_, ls_half_;
  int actor_every_, target_every_;
  float log_alpha_;
  float alpha_m_ = 0.0f, alpha_v_ = 0.0f;
  std::int64_t alpha_steps_ = 0;
};

}  // namespace csro::rl
