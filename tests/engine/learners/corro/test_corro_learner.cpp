// CORRO's three stages at tiny sizes: each trains what it should and nothing else, the same
// bytes on 1 and 2 threads, no heap use per update after set-up, and the config checks.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/learners/corro/corro_learner.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/point_data.hpp"

namespace {

using TinyDims = csro::learners::Dims<2, 2, 20, false, 4, 32, 16>;
using Corro = csro::learners::CorroLearner<TinyDims>;
using csro::test::ptrs;
using csro::test::random_buffers;

csro::config::Config tiny_config() {
  auto cfg = csro::config::defaults();
  cfg.env.name = "point_robot";
  cfg.env.n_tasks = 40;
  cfg.env.n_train_tasks = 30;
  cfg.env.n_eval_tasks = 10;
  cfg.algo.name = "corro";
  cfg.algo.use_brac = false;
  cfg.algo.meta_batch = 4;
  cfg.algo.embedding_batch_size = 32;
  cfg.algo.batch_size = 16;
  cfg.algo.latent_size = 20;
  cfg.corro.cvae_batch = 32;
  cfg.corro.nce_batch = 8;
  cfg.corro.nce_negatives = 4;
  return cfg;
}

std::map<std::string, std::vector<std::byte>> state_of(const Corro& c) {
  std::map<std::string, std::vector<std::byte>> out;
  c.save_state(
      [&](const std::string& name, const std::vector<std::byte>& bytes) { out[name] = bytes; });
  return out;
}

// n updates of a stage (a probe after each when `probe`); their mean loss
double run_stage(Corro& c, int stage, int n, csro::ThreadPool& pool,
                 const std::vector<const csro::TaskBuffer*>& train, bool probe = false) {
  c.begin_stage(stage);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    sum += c.stage_step(stage, pool, train)[0];
    if (probe) c.stage_probe(pool, train);
  }
  return sum / n;
}

Corro::StageRow row_of(float loss) {
  Corro::StageRow r;
  r.fill(loss);
  return r;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("corro learner: the CVAE learns, InfoNCE trains only the encoder, BRAC only the rest") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    const auto cfg = tiny_config();
    Corro::check_config(cfg, "tiny.toml");
    csro::ThreadPool pool(2);
    Corro corro(cfg, 3);
    CHECK(corro.arena().used() == Corro::arena_bytes(cfg));
    // stage sizes: 100 passes over 30 x 40 transitions in batches of 32; InfoNCE as many
    // updates as the RL stage
    CHECK(corro.stage_updates(0, train) == 3750);
    CHECK(corro.stage_updates(1, train) ==
          static_cast<std::int64_t>(cfg.algo.num_iterations) * cfg.algo.num_train_steps_per_itr);

    const auto s0 = state_of(corro);
    const double early = run_stage(corro, 0, 20, pool, train);
    const double late = run_stage(corro, 0, 200, pool, train);
    CHECK(std::isfinite(early));
    CHECK(late < early);  // the reconstruction improves
    const auto s1 = state_of(corro);
    CHECK(s1.at("cvae.decoder.params") != s0.at("cvae.decoder.params"));
    CHECK(s1.at("transition_encoder.params") == s0.at("transition_encoder.params"));

    const double nce = run_stage(corro, 1, 30, pool, train);
    CHECK(std::isfinite(nce));
    CHECK(nce > 0.0);
    const auto s2 = state_of(corro);
    CHECK(s2.at("transition_encoder.params") != s1.at("transition_encoder.params"));
    CHECK(s2.at("cvae.decoder.params") == s1.at("cvae.decoder.params"));  // generation only
    corro.end_stage(0, row_of(static_cast<float>(late)));
    corro.end_stage(1, row_of(static_cast<float>(nce)));

    for (int i = 0; i < 3; ++i) {
      const auto st = corro.step(pool, train);
      CHECK(std::isfinite(st.rl.qf_loss));
      CHECK(std::isfinite(st.rl.policy_loss));
      CHECK(st.nce_loss == static_cast<float>(nce));
    }
    const auto s3 = state_of(corro);
    CHECK(s3.at("transition_encoder.params") == s2.at("transition_encoder.params"));  // frozen
    CHECK(s3.at("aggregator.params") != s2.at("aggregator.params"));                  // through L_Q
    CHECK(s3.at("q1.params") != s2.at("q1.params"));

    csro::test::AllocationCount count;
    run_stage(corro, 0, 2, pool, train, /*probe=*/true);
    run_stage(corro, 1, 2, pool, train, /*probe=*/true);
    corro.step(pool, train);
    CHECK(count.delta() == 0);
  }

  TEST_CASE("corro learner: stage 1 logs L_CVAE's terms; the probe leaves the training's bytes") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    const auto cfg = tiny_config();
    csro::ThreadPool pool(1);
    Corro corro(cfg, 5);
    corro.begin_stage(0);
    const Corro::StageRow r = corro.stage_step(0, pool, train);
    // L_CVAE = beta KL + MSE s' + MSE r (the KL logged without beta)
    CHECK(r[0] == doctest::Approx(cfg.corro.cvae_beta * r[1] + r[2] + r[3]).epsilon(1e-5));
    CHECK(r[1] >= 0.0f);
    CHECK(r[2] > 0.0f);
    CHECK(r[3] > 0.0f);
    corro.begin_stage(1);
    const Corro::StageRow n = corro.stage_step(1, pool, train);
    CHECK(std::isfinite(n[0]));
    CHECK(std::isnan(n[1]));  // stage 2 has no CVAE terms
    const Corro::ProbeRow p = corro.stage_probe(pool, train);
    for (float v : p) CHECK(std::isfinite(v));
    CHECK(p[0] > 0.0f);   // generated r~ differ from r_q
    CHECK(p[4] >= 0.0f);  // active dims
    CHECK(p[4] <= static_cast<float>(csro::learners::CorroWidths::kCvaeLatent));
    for (int c = 5; c < 8; ++c) CHECK(std::fabs(p[static_cast<std::size_t>(c)]) <= 1.0f + 1e-5f);

    // the same updates with a probe after each end with the same bytes
    std::map<std::string, std::vector<std::byte>> states[2];
    for (int probe = 0; probe < 2; ++probe) {
      Corro c(cfg, 6);
      run_stage(c, 0, 4, pool, train, probe == 1);
      run_stage(c, 1, 4, pool, train, probe == 1);
      c.step(pool, train);
      states[probe] = state_of(c);
    }
    CHECK(states[0] == states[1]);
  }

  TEST_CASE(
      "corro learner: the same bytes on 1 and 2 threads; mean aggregation has no parameters") {
    const auto data = random_buffers(30, 2);
    const auto train = ptrs(data);
    for (const char* aggregator : {"selfattn", "mean"})
      for (const char* negatives : {"generative", "reward_randomize"}) {
        CAPTURE(aggregator);
        CAPTURE(negatives);
        auto cfg = tiny_config();
        cfg.corro.aggregator = aggregator;
        cfg.corro.negatives = negatives;
        std::map<std::string, std::vector<std::byte>> states[2];
        for (int threads = 1; threads <= 2; ++threads) {
          csro::ThreadPool pool(threads);
          Corro corro(cfg, 4);
          const auto before = state_of(corro);
          run_stage(corro, 0, 5, pool, train);
          run_stage(corro, 1, 5, pool, train);
          for (int i = 0; i < 2; ++i) corro.step(pool, train);
          states[threads - 1] = state_of(corro);
          CHECK((states[threads - 1].at("aggregator.params") == before.at("aggregator.params")) ==
                (std::string(aggregator) == "mean"));
        }
        CHECK(states[0] == states[1]);
      }
  }

  TEST_CASE("corro learner: the compiled widths are checked by key") {
    auto cfg = tiny_config();
    cfg.corro.encoder_hidden = 64;
    try {
      Corro::check_config(cfg, "tiny.toml");
      FAIL("a width the build does not have must be refused");
    } catch (const csro::Error& e) {
      CHECK(std::string(e.what()).find("corro.encoder_hidden") != std::string::npos);
      CHECK(std::string(e.what()).find("128 (compiled)") != std::string::npos);
    }
    cfg = tiny_config();
    cfg.algo.use_next_obs_in_context = true;  // CORRO's rows hold s' whatever this says
    CHECK_NOTHROW(Corro::check_config(cfg, "tiny.toml"));
  }
}
