// SacAgent: the pytorch_sac losses and gradients on a hand-made batch against a double-precision
// re-derivation, orthogonal init, the config shape checks, and no heap allocation in act/update.
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/rl/sac_behavior.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using csro::Rng;
using csro::nn::LayerShape;
using csro::nn::MlpCore;

// ---- a double-precision MLP over the agent's float parameters -------------------------------
struct RefNet {
  std::vector<LayerShape> shapes;
  std::vector<std::vector<double>> w, b;  // w[l]: in x out row-major
};

RefNet ref_of(const MlpCore& net) {
  RefNet r;
  const std::span<const float> p = net.params();
  for (int l = 0; l < net.layers(); ++l) {
    const LayerShape s = net.shape(l);
    r.shapes.push_back(s);
    r.w.emplace_back(p.begin() + static_cast<std::ptrdiff_t>(net.w_offset(l)),
                     p.begin() + static_cast<std::ptrdiff_t>(net.w_offset(l) + s.in * s.out));
    r.b.emplace_back(p.begin() + static_cast<std::ptrdiff_t>(net.b_offset(l)),
                     p.begin() + static_cast<std::ptrdiff_t>(net.b_offset(l) + s.out));
  }
  return r;
}

struct RefTape {
  std::vector<double> x;
  std::vector<std::vector<double>> y;  // post-activation per layer
  int rows = 0;
};

RefTape ref_forward(const RefNet& n, const std::vector<double>& x, int rows) {
  RefTape t;
  t.x = x;
  t.rows = rows;
  const std::vector<double>* in = &t.x;
  for (std::size_t l = 0; l < n.shapes.size(); ++l) {
    const LayerShape s = n.shapes[l];
    std::vector<double> y(static_cast<std::size_t>(rows * s.out));
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < s.out; ++j) {
        double acc = n.b[l][j];
        for (int i = 0; i < s.in; ++i) acc += (*in)[r * s.in + i] * n.w[l][i * s.out + j];
        const bool last = l + 1 == n.shapes.size();
        y[r * s.out + j] = last ? acc : (acc > 0 ? acc : 0.0);
      }
    t.y.push_back(std::move(y));
    in = &t.y.back();
  }
  return t;
}

struct RefGrads {
  std::vector<std::vector<double>> dw, db;
  std::vector<double> dx;
};

RefGrads ref_backward(const RefNet& n, const RefTape& t, std::vector<double> dy) {
  RefGrads g;
  const std::size_t L = n.shapes.size();
  g.dw.resize(L);
  g.db.resize(L);
  for (std::size_t l = L; l-- > 0;) {
    const LayerShape s = n.shapes[l];
    if (l + 1 != L)  // relu'
      for (std::size_t i = 0; i < dy.size(); ++i)
        if (t.y[l][i] <= 0) dy[i] = 0;
    const std::vector<double>& in = l == 0 ? t.x : t.y[l - 1];
    g.dw[l].assign(static_cast<std::size_t>(s.in * s.out), 0.0);
    g.db[l].assign(static_cast<std::size_t>(s.out), 0.0);
    std::vector<double> dx(static_cast<std::size_t>(t.rows * s.in), 0.0);
    for (int r = 0; r < t.rows; ++r)
      for (int j = 0; j < s.out; ++j) {
        const double d = dy[r * s.out + j];
        g.db[l][j] += d;
        for (int i = 0; i < s.in; ++i) {
          g.dw[l][i * s.out + j] += in[r * s.in + i] * d;
          dx[r * s.in + i] += n.w[l][i * s.out + j] * d;
        }
      }
    dy = std::move(dx);
  }
  g.dx = std::move(dy);
  return g;
}

// every gradient of `net` against the reference, within tol (relative to the largest)
void check_grads(const MlpCore& net, const RefGrads& g, double tol) {
  const std::span<const float> grads = net.grads();
  double scale = 1e-12;
  for (int l = 0; l < net.layers(); ++l)
    for (double v : g.dw[l]) scale = std::max(scale, std::abs(v));
  for (int l = 0; l < net.layers(); ++l) {
    const LayerShape s = net.shape(l);
    for (int i = 0; i < s.in * s.out; ++i)
      CHECK(std::abs(grads[net.w_offset(l) + i] - g.dw[l][i]) <= tol * scale);
    for (int j = 0; j < s.out; ++j)
      CHECK(std::abs(grads[net.b_offset(l) + j] - g.db[l][j]) <= tol * scale);
  }
}

constexpr int S = 2, A = 2, H = 4, B = 3;
using Tiny = csro::rl::SacAgent<S, A, H>;

csro::config::CollectConfig tiny_config() {
  csro::config::CollectConfig c;
  c.hidden_size = H;  // not read by the agent
  c.batch_size = B;
  c.lr = 1e-2;
  c.discount = 0.9;
  c.init_temperature = 0.2;
  c.target_entropy_per_dim = -1.0;
  c.critic_tau = 0.1;
  c.critic_target_update_every = 1;
  c.actor_update_every = 1;
  c.log_std_min = -5.0;
  c.log_std_max = 2.0;
  return c;
}

// The tanh-Gaussian sample of a double reference actor: log_std map, u, a and logp (rlkit form).
struct RefSample {
  RefTape tape;
  std::vector<double> tanh_x, log_std, a, logp;
};
RefSample ref_sample(const RefNet& actor, const std::vector<double>& obs, const double* eps,
                     double ls_min, double ls_max) {
  RefSample s;
  s.tape = ref_forward(actor, obs, B);
  const std::vector<double>& out = s.tape.y.back();
  s.tanh_x.resize(B * A);
  s.log_std.resize(B * A);
  s.a.resize(B * A);
  s.logp.assign(B, 0.0);
  for (int r = 0; r < B; ++r)
    for (int d = 0; d < A; ++d) {
      const int i = r * A + d;
      const double mean = out[r * 2 * A + d];
      s.tanh_x[i] = std::tanh(out[r * 2 * A + A + d]);
      s.log_std[i] = ls_min + 0.5 * (ls_max - ls_min) * (s.tanh_x[i] + 1.0);
      const double u = mean + std::exp(s.log_std[i]) * eps[i];
      s.a[i] = std::tanh(u);
      s.logp[r] += -0.5 * eps[i] * eps[i] - s.log_std[i] - 0.5 * std::log(2 * std::numbers::pi) -
                   std::log(1.0 - s.a[i] * s.a[i] + 1e-6);
    }
  return s;
}

std::vector<double> concat(const std::vector<double>& obs, const std::vector<double>& act) {
  std::vector<double> x;
  for (int r = 0; r < B; ++r) {
    for (int i = 0; i < S; ++i) x.push_back(obs[r * S + i]);
    for (int i = 0; i < A; ++i) x.push_back(act[r * A + i]);
  }
  return x;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("sac: losses and gradients match a double re-derivation") {
    const csro::config::CollectConfig c = tiny_config();
    Tiny agent(c, 11, 0);
    const std::vector<double> obs{0.3, -0.5, -0.2, 0.8, 0.9, 0.1};
    const std::vector<double> act{0.5, -0.25, -0.75, 0.4, 0.1, 0.9};
    const std::vector<double> rew{-1.2, -0.4, -0.9};
    const std::vector<double> next{0.35, -0.45, -0.25, 0.75, 0.95, 0.05};
    const std::vector<double> not_done{1, 0, 1};
    const float eps_next[B * A] = {0.3f, -1.1f, 0.7f, 0.2f, -0.5f, 1.4f};
    const float eps_pi[B * A] = {-0.8f, 0.45f, 1.2f, -0.3f, 0.05f, -0.6f};
    csro::rl::SacBatch& in = agent.batch();
    REQUIRE(in.rows == B);
    for (int i = 0; i < B * S; ++i) {
      in.obs[i] = static_cast<float>(obs[i]);
      in.next_obs[i] = static_cast<float>(next[i]);
    }
    for (int i = 0; i < B * A; ++i) in.act[i] = static_cast<float>(act[i]);
    for (int r = 0; r < B; ++r) {
      in.reward[r] = static_cast<float>(rew[r]);
      in.not_done[r] = static_cast<float>(not_done[r]);
    }
    // inputs as the float values the agent sees
    std::vector<double> obs_f, act_f, rew_f, next_f, en, ep;
    for (int i = 0; i < B * S; ++i) obs_f.push_back(in.obs[i]), next_f.push_back(in.next_obs[i]);
    for (int i = 0; i < B * A; ++i)
      act_f.push_back(in.act[i]), en.push_back(eps_next[i]), ep.push_back(eps_pi[i]);
    for (int r = 0; r < B; ++r) rew_f.push_back(in.reward[r]);

    const RefNet actor0 = ref_of(agent.actor().core());
    const RefNet q1_0 = ref_of(agent.q1().core()), q2_0 = ref_of(agent.q2().core());
    const RefNet t1_0 = ref_of(agent.q1_target().core()), t2_0 = ref_of(agent.q2_target().core());
    const double log_alpha0 = agent.log_alpha();
    CHECK(log_alpha0 == doctest::Approx(std::log(0.2)).epsilon(1e-6));
    const double alpha = std::exp(log_alpha0);

    const csro::rl::SacUpdateStats st = agent.update_with_noise(1, eps_next, eps_pi);
    CHECK(st.actor_updated);
    CHECK(st.target_updated);
    CHECK(st.alpha == doctest::Approx(alpha).epsilon(1e-6));

    // critic: y = r + not_done * gamma * (min Qt(s', a') - alpha logp(a'))
    const RefSample sn = ref_sample(actor0, next_f, en.data(), -5.0, 2.0);
    const std::vector<double> xn = concat(next_f, sn.a);
    const RefTape tt1 = ref_forward(t1_0, xn, B), tt2 = ref_forward(t2_0, xn, B);
    std::vector<double> y(B);
    for (int r = 0; r < B; ++r) {
      const double tv = std::min(tt1.y.back()[r], tt2.y.back()[r]) - alpha * sn.logp[r];
      y[r] = rew_f[r] + not_done[r] * 0.9 * tv;
    }
    const std::vector<double> xd = concat(obs_f, act_f);
    const RefTape c1 = ref_forward(q1_0, xd, B), c2 = ref_forward(q2_0, xd, B);
    double loss = 0.0;
    std::vector<double> d1(B), d2(B);
    for (int r = 0; r < B; ++r) {
      const double e1 = c1.y.back()[r] - y[r], e2 = c2.y.back()[r] - y[r];
      loss += (e1 * e1 + e2 * e2) / B;
      d1[r] = 2 * e1 / B;
      d2[r] = 2 * e2 / B;
    }
    CHECK(st.critic_loss == doctest::Approx(loss).epsilon(1e-5));
    check_grads(agent.q1().core(), ref_backward(q1_0, c1, d1), 1e-5);
    check_grads(agent.q2().core(), ref_backward(q2_0, c2, d2), 1e-5);

    // actor: L = mean(alpha logp(a~) - min(Q1, Q2)(s, a~)) with the just-updated critics
    const RefNet q1_1 = ref_of(agent.q1().core()), q2_1 = ref_of(agent.q2().core());
    const RefSample sp = ref_sample(actor0, obs_f, ep.data(), -5.0, 2.0);
    const std::vector<double> xp = concat(obs_f, sp.a);
    const RefTape p1 = ref_forward(q1_1, xp, B), p2 = ref_forward(q2_1, xp, B);
    double aloss = 0.0, logp_mean = 0.0;
    std::vector<double> g1(B, 0.0), g2(B, 0.0);
    for (int r = 0; r < B; ++r) {
      const double v1 = p1.y.back()[r], v2 = p2.y.back()[r];
      aloss += (alpha * sp.logp[r] - std::min(v1, v2)) / B;
      logp_mean += sp.logp[r] / B;
      (v1 <= v2 ? g1 : g2)[r] = -1.0 / B;
    }
    CHECK(st.actor_loss == doctest::Approx(aloss).epsilon(1e-5));
    CHECK(st.entropy == doctest::Approx(-logp_mean).epsilon(1e-5));
    const RefGrads gx1 = ref_backward(q1_1, p1, g1), gx2 = ref_backward(q2_1, p2, g2);
    std::vector<double> d_out(B * 2 * A);
    for (int r = 0; r < B; ++r)
      for (int d = 0; d < A; ++d) {
        const int i = r * A + d;
        const double ga = gx1.dx[r * (S + A) + S + d] + gx2.dx[r * (S + A) + S + d];
        const double gl = alpha / B;
        const double a = sp.a[i], om = 1.0 - a * a;
        const double gu = ga * om + gl * 2 * a * om / (om + 1e-6);
        const double gls = gu * std::exp(sp.log_std[i]) * ep[i] - gl;
        d_out[r * 2 * A + d] = gu;
        d_out[r * 2 * A + A + d] = gls * 3.5 * (1.0 - sp.tanh_x[i] * sp.tanh_x[i]);
      }
    check_grads(agent.actor().core(), ref_backward(actor0, sp.tape, d_out), 2e-5);

    // temperature: L = alpha * mean(-logp - target_entropy), target_entropy = -A
    const double cmean = -logp_mean + 2.0;
    CHECK(st.alpha_loss == doctest::Approx(alpha * cmean).epsilon(1e-5));
    const double g = alpha * cmean;  // d L / d log_alpha; the first Adam step is lr g / (|g| + eps)
    CHECK(agent.log_alpha() ==
          doctest::Approx(log_alpha0 - 1e-2 * g / (std::abs(g) + 1e-8)).epsilon(1e-6));

    // targets: Polyak with tau 0.1 towards the updated critics
    const RefNet t1_1 = ref_of(agent.q1_target().core());
    for (std::size_t l = 0; l < t1_1.w.size(); ++l)
      for (std::size_t i = 0; i < t1_1.w[l].size(); ++i)
        CHECK(t1_1.w[l][i] ==
              doctest::Approx(0.9 * t1_0.w[l][i] + 0.1 * q1_1.w[l][i]).epsilon(1e-5));
  }

  TEST_CASE("sac: actor and target updates follow their periods") {
    csro::config::CollectConfig c = tiny_config();
    c.actor_update_every = 2;
    c.critic_target_update_every = 3;
    Tiny agent(c, 3, 1);
    for (int i = 0; i < B * S; ++i) agent.batch().obs[i] = agent.batch().next_obs[i] = 0.1f * i;
    for (int i = 0; i < B * A; ++i) agent.batch().act[i] = 0.2f;
    for (int r = 0; r < B; ++r) agent.batch().reward[r] = -1.0f, agent.batch().not_done[r] = 1.0f;
    const float la = agent.log_alpha();
    csro::rl::SacUpdateStats st = agent.update(1);
    CHECK_FALSE(st.actor_updated);
    CHECK_FALSE(st.target_updated);
    CHECK(agent.log_alpha() == la);
    st = agent.update(2);
    CHECK(st.actor_updated);
    CHECK(agent.log_alpha() != la);
    st = agent.update(3);
    CHECK(st.target_updated);
    CHECK(agent.update_flops(true) > agent.update_flops(false));
  }

  TEST_CASE("sac: orthogonal init gives orthonormal columns or rows") {
    csro::Arena arena("ortho", 1 << 20);
    using Net = csro::nn::Mlp<csro::nn::Act::identity, 3, 16, 5>;
    Net net(arena, "net");
    Rng rng(1, "ortho", 0);
    csro::rl::orthogonal_init(net.core(), rng);
    // layer 0: torch weight 16 x 3 (tall): its columns, our rows, are orthonormal
    auto w0 = net.layer<0>().weights();  // 3 x 16
    const Eigen::MatrixXf g0 = w0 * w0.transpose();
    CHECK((g0 - Eigen::MatrixXf::Identity(3, 3)).cwiseAbs().maxCoeff() < 1e-5f);
    // layer 1: torch weight 5 x 16 (wide): its rows, our columns, are orthonormal
    auto w1 = net.layer<1>().weights();  // 16 x 5
    const Eigen::MatrixXf g1 = w1.transpose() * w1;
    CHECK((g1 - Eigen::MatrixXf::Identity(5, 5)).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK(net.layer<0>().bias().cwiseAbs().maxCoeff() == 0.0f);
    // same stream, same bytes
    Net other(arena, "other");
    Rng rng2(1, "ortho", 0);
    csro::rl::orthogonal_init(other.core(), rng2);
    CHECK(std::memcmp(net.core().params().data(), other.core().params().data(),
                      net.core().params().size_bytes()) == 0);
  }

  TEST_CASE("sac: uncompiled hidden sizes are errors naming the key") {
    csro::config::CollectConfig c;
    c.hidden_size = 512;
    try {
      csro::rl::check_sac_shape(c);
      FAIL("no error");
    } catch (const csro::Error& e) {
      CHECK(e.info().key == "collect.hidden_size");
      CHECK(e.info().expected.find("256, 1024") != std::string::npos);
      CHECK(e.info().found == "512");
    }
    c.hidden_size = 256;
    c.hidden_layers = 3;
    try {
      csro::rl::check_sac_shape(c);
      FAIL("no error");
    } catch (const csro::Error& e) {
      CHECK(e.info().key == "collect.hidden_layers");
    }
    c.hidden_layers = 2;
    CHECK_NOTHROW(csro::rl::check_sac_shape(c));
  }

  TEST_CASE("sac: act and update allocate nothing after set-up") {
    csro::config::CollectConfig c;
    c.hidden_size = 256;
    c.batch_size = 64;
    using Agent = csro::rl::SacAgent<2, 2, 256>;
    Agent agent(c, 0, 0);
    for (int i = 0; i < 64 * 2; ++i) {
      agent.batch().obs[i] = agent.batch().next_obs[i] = 0.01f * static_cast<float>(i % 17);
      agent.batch().act[i] = 0.5f;
    }
    for (int r = 0; r < 64; ++r) agent.batch().reward[r] = -1.0f, agent.batch().not_done[r] = 1.0f;
    Rng rng(0, "test", 0);
    Agent::Obs obs(0.1f, -0.2f);
    {
      csro::test::AllocationCount count;  // prove the counter fires
      auto* p = new int(3);
      CHECK(count.delta() > 0);
      delete p;
    }
    agent.update(0);  // warm-up
    csro::test::AllocationCount count;
    for (int s = 1; s <= 4; ++s) {
      Agent::Action a = agent.act(obs, true, rng);
      a += agent.act(obs, false, rng);
      CHECK(std::isfinite(a[0]));
      const csro::rl::SacUpdateStats st = agent.update(s);
      CHECK(std::isfinite(st.critic_loss));
    }
    CHECK(count.delta() == 0);
  }
}
