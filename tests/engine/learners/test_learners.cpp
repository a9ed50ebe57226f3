#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/core/rng.hpp"
#include "engine/eval/protocols.hpp"
#include "engine/learners/registry.hpp"
#include "envs/point_robot/point_robot.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/point_data.hpp"

namespace {

using csro::test::ptrs;
using csro::test::random_buffers;

using TinyDims = csro::learners::Dims<2, 2, 20, false, 4, 32, 16>;
using Tiny = csro::learners::CsroLearner<TinyDims>;
using TinyPearl = csro::learners::OffPearlLearner<TinyDims>;

csro::config::Config tiny_config(const std::string& algo = "csro") {
  auto cfg = csro::config::defaults();
  cfg.env.name = "point_robot";
  cfg.env.n_tasks = 40;
  cfg.env.n_train_tasks = 30;
  cfg.env.n_eval_tasks = 10;
  cfg.algo.name = algo;
  cfg.algo.use_brac = false;
  cfg.algo.use_club = true;  // "focal" must switch it off by itself
  cfg.algo.meta_batch = 4;
  cfg.algo.embedding_batch_size = 32;
  cfg.algo.batch_size = 16;
  cfg.algo.discount = 0.9;
  cfg.algo.reward_scale = 100;
  cfg.algo.latent_size = 20;
  return cfg;
}

template <class Learner>
std::map<std::string, std::vector<std::byte>> state_of(const Learner& t) {
  std::map<std::string, std::vector<std::byte>> out;
  t.save_state(
      [&](const std::string& name, const std::vector<std::byte>& bytes) { out[name] = bytes; });
  return out;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("csro learner: steps give finite losses and the config checks name the key") {
    const auto data = random_buffers(30, 3);
    const auto train = ptrs(data);
    auto cfg = tiny_config();
    Tiny::check_config(cfg, "tiny.toml");
    csro::ThreadPool pool(2);
    Tiny trainer(cfg, 1);
    // the arena holds exactly what the dry run measured: every buffer persists
    CHECK(trainer.arena().used() == Tiny::arena_bytes(cfg));
    CHECK(trainer.arena().capacity() == Tiny::arena_bytes(cfg));
    for (int i = 0; i < 5; ++i) {
      const auto st = trainer.step(pool, train);
      CHECK(std::isfinite(st.qf_loss));
      CHECK(std::isfinite(st.vf_loss));
      CHECK(std::isfinite(st.policy_loss));
      CHECK(std::isfinite(st.vd_loss));
      CHECK(std::isfinite(st.club_loss));
      CHECK(st.z_loss > 0.0f);
    }
    cfg.algo.latent_size = 21;
    try {
      Tiny::check_config(cfg, "tiny.toml");
      FAIL("a latent size the build does not have must be refused");
    } catch (const csro::Error& e) {
      CHECK(std::string(e.what()).find("algo.latent_size") != std::string::npos);
      CHECK(std::string(e.what()).find("tiny.toml") != std::string::npos);
    }
  }

  TEST_CASE("csro learner: identical state bytes with 1 and 2 threads") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    const auto cfg = tiny_config();
    std::map<std::string, std::vector<std::byte>> states[2];
    for (int threads = 1; threads <= 2; ++threads) {
      csro::ThreadPool pool(threads);
      Tiny trainer(cfg, 5);
      for (int i = 0; i < 8; ++i) trainer.step(pool, train);
      states[threads - 1] = state_of(trainer);
    }
    REQUIRE(states[0].size() == states[1].size());
    for (const auto& [name, bytes] : states[0]) {
      CAPTURE(name);
      CHECK(bytes == states[1][name]);
    }
  }

  TEST_CASE("csro learner: no heap allocation per training step after set-up") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    csro::ThreadPool pool(2);
    Tiny trainer(tiny_config(), 2);
    trainer.step(pool, train);  // warm-up
    csro::test::AllocationCount count;
    for (int i = 0; i < 10; ++i) trainer.step(pool, train);
    CHECK(count.delta() == 0);
  }

  TEST_CASE(
      "csro learner: club_negatives = batch trains differently, with the same bytes on 1 and 2 "
      "threads and no heap use per step") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    auto cfg = tiny_config();
    cfg.algo.club_negatives = "batch";
    std::map<std::string, std::vector<std::byte>> states[2];
    float club_loss[2] = {0, 0};
    for (int threads = 1; threads <= 2; ++threads) {
      csro::ThreadPool pool(threads);
      Tiny trainer(cfg, 5);
      trainer.step(pool, train);
      csro::test::AllocationCount count;
      for (int i = 0; i < 7; ++i) club_loss[threads - 1] = trainer.step(pool, train).club_loss;
      CHECK(count.delta() == 0);
      states[threads - 1] = state_of(trainer);
    }
    CHECK(std::isfinite(club_loss[0]));
    CHECK(club_loss[0] == club_loss[1]);
    for (const auto& [name, bytes] : states[0]) {
      CAPTURE(name);
      CHECK(bytes == states[1][name]);
    }
    // the same seed within tasks: another encoder after 8 steps
    csro::ThreadPool pool(1);
    Tiny within(tiny_config(), 5);
    for (int i = 0; i < 8; ++i) within.step(pool, train);
    CHECK(state_of(within)["encoder.params"] != states[0]["encoder.params"]);
  }

  TEST_CASE("csro learner: FOCAL is the same learner without the CLUB terms") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    csro::ThreadPool pool(1);
    // the registration turns CLUB off whatever the config says
    const auto cfg = csro::learners::FocalRegistration::configure(tiny_config("focal"));
    CHECK_FALSE(cfg.algo.use_club);
    Tiny focal(cfg, 3);
    const auto st = focal.step(pool, train);
    CHECK(st.vd_loss == 0.0f);
    CHECK(st.club_loss == 0.0f);
    CHECK(st.z_loss > 0.0f);
  }

  TEST_CASE("offpearl learner: KL and Q loss train the probabilistic encoder without heap use") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    csro::ThreadPool pool(2);
    auto cfg = tiny_config("offpearl");
    TinyPearl::check_config(cfg, "tiny.toml");
    TinyPearl pearl(cfg, 6);
    const auto before = state_of(pearl);
    REQUIRE(before.count("pearl_encoder.params") == 1);  // saved only for offpearl
    CHECK(before.count("encoder.params") == 0);          // and it has no CSRO encoder or CLUB net
    CHECK(before.count("club.params") == 0);
    CHECK(state_of(Tiny(tiny_config(), 6)).count("pearl_encoder.params") == 0);
    const auto st = pearl.step(pool, train);
    CHECK(st.vd_loss == 0.0f);  // no CLUB
    CHECK(st.club_loss == 0.0f);
    CHECK(st.z_loss > 0.0f);  // L_KL
    CHECK(std::isfinite(st.qf_loss));
    const auto after = state_of(pearl);
    CHECK(after.at("pearl_encoder.params") != before.at("pearl_encoder.params"));
    // the actor-critic starts where CSRO's does (one init stream order, learner.hpp)
    CHECK(before.at("policy.params") == state_of(Tiny(tiny_config(), 6)).at("policy.params"));

    // with kl_lambda = 0 only the Q loss reaches the encoder, and it still moves
    cfg.algo.kl_lambda = 0.0;
    TinyPearl q_only(cfg, 6);
    const auto q_before = state_of(q_only);
    q_only.step(pool, train);
    CHECK(state_of(q_only).at("pearl_encoder.params") != q_before.at("pearl_encoder.params"));

    csro::test::AllocationCount count;
    for (int i = 0; i < 5; ++i) pearl.step(pool, train);
    CHECK(count.delta() == 0);

    // meta-test: the prior z is a draw from N(0, I), the posterior a sample around its mean
    csro::Rng rng(2, "test.pearl", 0);
    float z0[20], z1[20];
    pearl.prior_z(rng, z0);
    bool nonzero = false;
    for (float v : z0) nonzero = nonzero || v != 0.0f;
    CHECK(nonzero);
    std::vector<float> ctx(40 * 5, 0.1f);
    pearl.infer_z(pool, ctx.data(), 40, rng, z0);
    pearl.infer_z(pool, ctx.data(), 40, rng, z1);
    bool differs = false;
    for (int d = 0; d < 20; ++d) {
      CHECK(std::isfinite(z0[d]));
      differs = differs || z0[d] != z1[d];
    }
    CHECK(differs);  // two posterior samples
  }

  TEST_CASE(
      "brac (csro and offpearl learners): dual critic steps and alpha dual ascent - no heap - same "
      "bytes on 1 and 2 "
      "threads") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    auto check_brac = [&]<class Learner>(const char* algo) {
      CAPTURE(algo);
      auto cfg = tiny_config(algo);
      cfg.algo.use_brac = true;
      cfg.algo.alpha_init = 50.0;
      Learner::check_config(cfg, "tiny.toml");
      std::map<std::string, std::vector<std::byte>> states[2];
      for (int threads = 1; threads <= 2; ++threads) {
        csro::ThreadPool pool(threads);
        Learner trainer(cfg, 8);
        const auto before = state_of(trainer);
        REQUIRE(before.count("dual_critic.params") == 1);
        float alpha_before = 50.0f;
        for (int i = 0; i < 4; ++i) {
          const auto st = trainer.step(pool, train);
          CHECK(std::isfinite(st.dual_critic_loss));
          CHECK(std::isfinite(st.divergence));
          CHECK(std::isfinite(st.policy_loss));
          // alpha_var += 1.0 * (D - 0.05), used clipped to [0, alpha_max]
          CHECK(st.alpha ==
                doctest::Approx(std::clamp(alpha_before + (st.divergence - 0.05f), 0.0f, 2000.0f)));
          alpha_before = st.alpha;
        }
        const auto after = state_of(trainer);
        CHECK(after.at("dual_critic.params") != before.at("dual_critic.params"));
        csro::test::AllocationCount count;
        trainer.step(pool, train);
        CHECK(count.delta() == 0);
        states[threads - 1] = state_of(trainer);
      }
      CHECK(states[0] == states[1]);
    };
    check_brac.operator()<Tiny>("csro");
    check_brac.operator()<TinyPearl>("offpearl");
    // the true gradient penalty path: deterministic and without heap use
    auto cfg = tiny_config();
    cfg.algo.use_brac = true;
    cfg.algo.true_gradient_penalty = true;
    std::map<std::string, std::vector<std::byte>> gp[2];
    for (int threads = 1; threads <= 2; ++threads) {
      csro::ThreadPool pool(threads);
      Tiny trainer(cfg, 8);
      for (int i = 0; i < 3; ++i) CHECK(std::isfinite(trainer.step(pool, train).dual_critic_loss));
      csro::test::AllocationCount count;
      trainer.step(pool, train);
      CHECK(count.delta() == 0);
      gp[threads - 1] = state_of(trainer);
    }
    CHECK(gp[0] == gp[1]);
    // (a fresh critic's |c| and ||dc/da|| are both far below 1, so neither penalty acts yet and
    // the two modes agree here; the penalty itself is checked by its fixture and by the finite
    // differences of MlpCore::input_gradient_backward)

    // without BRAC no dual critic is saved (point-robot checkpoints keep their layout)
    CHECK(state_of(Tiny(tiny_config(), 8)).count("dual_critic.params") == 0);
  }

  TEST_CASE("meta-test protocols: episode counts and scores follow the reference schedules") {
    const auto data = random_buffers(40, 2);
    csro::ThreadPool pool(1);
    Tiny trainer(tiny_config(), 4);
    csro::eval::Evaluator<csro::envs::PointRobot, Tiny> ev(trainer, pool, false);
    csro::envs::PointRobot env(40);
    const csro::eval::Schedule sched{400, 1, 200};
    csro::Rng rng(1, "test.eval", 0);
    // point: 20 episodes of 20 steps for every protocol (spec 5.2-5.4)
    for (auto p : csro::eval::kProtocols) {
      CAPTURE(csro::eval::protocol_name(p));
      const auto run = ev.run(env, 6, p, sched, rng, data[6].get());
      CHECK(run.episodes.size() == 20);
      for (const auto& ep : run.episodes) CHECK(ep.length == 20);
      CHECK(run.score() == run.episodes.back().ret);
      CHECK(run.score() < 0.0f);
      // the first episode is played with the prior z = 0 in the online protocols
      if (p != csro::eval::Protocol::offline) {
        for (float zd : run.episodes.front().z) CHECK(zd == 0.0f);
        bool nonzero = false;
        for (float zd : run.episodes.back().z) nonzero = nonzero || zd != 0.0f;
        CHECK(nonzero);
      }
    }
  }
}
