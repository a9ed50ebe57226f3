// collect<PointRobot>: tiny runs that check the schedule, the files, determinism across thread
// counts, resume, hash mismatches, and that SAC learns the point robot.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/collect/collect.hpp"
#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/data/dataset.hpp"
#include "engine/data/hash.hpp"
#include "envs/point_robot/point_robot.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using csro::envs::PointRobot;

csro::config::Config tiny(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"env.n_tasks=3",
                                   "env.n_train_tasks=2",
                                   "env.n_eval_tasks=1",
                                   "algo.meta_batch=2",
                                   "collect.hidden_size=256",
                                   "collect.batch_size=64",
                                   "collect.total_steps=400",
                                   "collect.seed_steps=100",
                                   "collect.eval_every=100",
                                   "collect.det_eval_episodes=1",
                                   "collect.sample_eval_episodes=3",
                                   "data.n_trj=3",
                                   "data.train_epoch=[200, 400, 100]",
                                   "data.eval_epoch=[200, 400, 100]"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  std::vector<csro::config::Override> ov;
  for (const std::string& s : sets) ov.push_back(csro::config::parse_override(s));
  return csro::config::load_file(fs::path(CSRO_SOURCE_DIR) / "configs" / "point_robot.toml", ov);
}

// sha256 of every file under dir (relative path -> digest), timing excluded
std::map<std::string, std::string> digests(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel == "collect_timing.csv") continue;
    out[rel] = csro::sha256_file(e.path());
  }
  return out;
}

csro::collect::Options quiet() {
  csro::collect::Options o;
  o.progress = false;
  return o;
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE("collect: datasets load back with the schedule's rows and labels") {
    csro::test::TempDir dir("collect-load");
    const csro::config::Config cfg = tiny();
    csro::ThreadPool pool(2);
    csro::collect::Options opt;
    std::FILE* log = std::tmpfile();
    REQUIRE(log != nullptr);
    opt.progress_out = log;
    const csro::collect::Result r = csro::collect::collect<PointRobot>(cfg, pool, dir.path(), opt);
    {
      // the progress bar counts the env steps of all tasks
      std::rewind(log);
      std::string text(4096, '\0');
      text.resize(std::fread(text.data(), 1, text.size(), log));
      std::fclose(log);
      CHECK(text.find("collect") != std::string::npos);
      CHECK(text.find("1200/1200") != std::string::npos);
    }
    // evaluations at 100 (label outside the data range: det only), 200 and 300; none at 400
    REQUIRE(r.rows.size() == 9);
    for (int t = 0; t < 3; ++t) {
      CHECK(r.rows[t * 3].task == t);
      CHECK(r.rows[t * 3].label == 100);
      CHECK(std::isnan(r.rows[t * 3].sample_return_mean));
      CHECK(r.rows[t * 3 + 1].label == 200);
      CHECK(r.rows[t * 3 + 2].label == 300);
      CHECK(r.rows[t * 3 + 2].step == 300);
      CHECK(std::isfinite(r.rows[t * 3 + 2].sample_return_mean));
      CHECK(r.rows[t * 3 + 2].det_return < 0.0);
    }
    CHECK(r.updates == 3 * 300);
    CHECK(r.update_gflops() > 0.0);
    CHECK(fs::exists(dir / "collect.csv"));
    CHECK(fs::exists(dir / "collect_timing.csv"));

    const std::string hash = csro::collect::dataset_hash(cfg);
    PointRobot env(3);
    for (int t = 0; t < 3; ++t) {
      CHECK(fs::exists(csro::collect::checkpoint_path(dir.path(), t, 200)));
      CHECK(fs::exists(csro::collect::checkpoint_path(dir.path(), t, 300)));
      CHECK_FALSE(fs::exists(csro::collect::checkpoint_path(dir.path(), t, 100)));
      csro::DatasetExpect ex;
      ex.obs_dim = 2;
      ex.act_dim = 2;
      ex.config_hash = hash;
      ex.env_name = "point_robot";
      const csro::TaskBuffer buf =
          csro::load_dataset(csro::collect::dataset_path(cfg, dir.path(), t), ex);
      REQUIRE(buf.size() == 2 * 3 * 20);  // labels x episodes x steps
      CHECK(buf.info().task_index == t);
      REQUIRE(buf.task_params().size() == 2);
      CHECK(buf.task_params()[0] == env.task_params(t)[0]);
      CHECK(buf.task_params()[1] == env.task_params(t)[1]);
      const csro::TransitionArrays a = buf.arrays();
      for (std::size_t i = 0; i < buf.size(); ++i) {
        const bool last = i % 20 == 19;
        CHECK(a.terminals[i] == (last ? 1 : 0));
        CHECK(a.timeouts[i] == (last ? 1 : 0));
        CHECK(a.behavior_step[i] == (i < 60 ? 200 : 300));
        CHECK(std::abs(a.actions[2 * i]) <= 1.0f);
        // the first step of every trajectory starts at the origin
        if (i % 20 == 0) CHECK(a.observations[2 * i] == 0.0f);
        // rewards are minus the distance to the goal after the move
        const float dx = a.next_observations[2 * i] - env.task_params(t)[0];
        const float dy = a.next_observations[2 * i + 1] - env.task_params(t)[1];
        CHECK(a.rewards[i] == doctest::Approx(-std::sqrt(dx * dx + dy * dy)).epsilon(1e-6));
      }
    }
    // the behaviour checkpoint loads back into an agent
    const csro::Checkpoint ck =
        csro::Checkpoint::read(csro::collect::checkpoint_path(dir.path(), 1, 300), hash);
    csro::rl::SacAgent<2, 2, 256> agent(cfg.collect, 99, 99);
    CHECK_NOTHROW(agent.load(ck));
  }

  // slow: three collections (1 thread, 2 threads, a resume); the other collect tests put the
  // collection under ASan once
  TEST_CASE("collect: same bytes for 1 and 2 threads and resume skips finished tasks" *
            doctest::test_suite("slow")) {
    csro::test::TempDir a("collect-det-a"), b("collect-det-b");
    const csro::config::Config cfg = tiny();
    {
      csro::ThreadPool one(1);
      csro::collect::collect<PointRobot>(cfg, one, a.path(), quiet());
    }
    csro::ThreadPool two(2);
    csro::collect::collect<PointRobot>(cfg, two, b.path(), quiet());
    const auto da = digests(a.path()), db = digests(b.path());
    CHECK(da.size() == 3 + 3 * 2 + 3 + 1);  // datasets, checkpoints, task logs, collect.csv
    CHECK(da == db);

    // everything done: nothing runs, nothing changes
    const csro::collect::Result again =
        csro::collect::collect<PointRobot>(cfg, two, a.path(), quiet());
    CHECK(again.skipped == std::vector<int>{0, 1, 2});
    CHECK(again.updates == 0);
    CHECK(again.rows.size() == 9);
    CHECK(digests(a.path()) == da);

    // a missing dataset: only that task runs again, to the same bytes
    fs::remove(csro::collect::dataset_path(cfg, a.path(), 1));
    const csro::collect::Result part =
        csro::collect::collect<PointRobot>(cfg, two, a.path(), quiet());
    CHECK(part.skipped == std::vector<int>{0, 2});
    CHECK(part.updates == 300);
    CHECK(digests(a.path()) == da);
  }

  TEST_CASE("collect: a dataset from another config is an error naming the file") {
    csro::test::TempDir dir("collect-hash");
    csro::ThreadPool pool(2);
    csro::collect::collect<PointRobot>(tiny(), pool, dir.path(), quiet());
    const std::string before = csro::sha256_file(dir / "datasets/task_00.h5");
    // loader-only keys and the learner's seed keep the hash (a sweep's seeds share one
    // collection); the collection's own seed does not
    CHECK(csro::collect::dataset_hash(tiny({"data.n_trj=2"})) ==
          csro::collect::dataset_hash(tiny()));
    CHECK(csro::collect::dataset_hash(tiny({"util.seed=3"})) ==
          csro::collect::dataset_hash(tiny()));
    try {
      csro::collect::collect<PointRobot>(tiny({"collect.seed=1"}), pool, dir.path(), quiet());
      FAIL("no error");
    } catch (const csro::Error& e) {
      CHECK(e.info().file.find("task_00.h5") != std::string::npos);
      CHECK(e.info().key == "config_hash");
    }
    CHECK(csro::sha256_file(dir / "datasets/task_00.h5") == before);
  }

  TEST_CASE("collect: configs the compiled agents cannot run are errors naming the key") {
    csro::test::TempDir dir("collect-bad");
    csro::ThreadPool pool(1);
    auto key_of = [&](const csro::config::Config& cfg) {
      try {
        csro::collect::collect<PointRobot>(cfg, pool, dir.path(), quiet());
      } catch (const csro::Error& e) {
        return e.info().key;
      }
      return std::string("no error");
    };
    CHECK(key_of(tiny({"collect.hidden_size=512"})) == "collect.hidden_size");
    CHECK(key_of(tiny({"collect.hidden_layers=3"})) == "collect.hidden_layers");
    CHECK(key_of(tiny({"env.max_path_length=30"})) == "env.max_path_length");
    CHECK(dir.entries().empty());
  }

  TEST_CASE("collect: SAC learns the point robot" * doctest::test_suite("slow")) {
    // one task (the shard option), hidden 256: the deterministic return of the last checkpoint
    // against the first, untrained one. That one stays at the origin (zero biases, so
    // tanh(mean(0)) = 0) for a return of -20, about what uniform random actions get (mean
    // -20.3, episode std 3.0, measured over 4000 episodes of the 40 tasks). A straight path to
    // the goal gets about -4.5.
    csro::test::TempDir dir("collect-learn");
    const csro::config::Config cfg =
        tiny({"collect.batch_size=128", "collect.lr=0.0003", "collect.total_steps=2500",
              "collect.seed_steps=500", "collect.eval_every=500", "collect.sample_eval_episodes=2",
              "data.n_trj=2", "data.train_epoch=[2000, 2500, 500]",
              "data.eval_epoch=[2000, 2500, 500]"});
    csro::ThreadPool pool(1);
    csro::collect::Options opt = quiet();
    opt.tasks = {1};
    const csro::collect::Result r = csro::collect::collect<PointRobot>(cfg, pool, dir.path(), opt);
    REQUIRE(r.rows.size() == 4);
    const auto first = r.rows.front(), last = r.rows.back();
    MESSAGE("det return " << first.det_return << " at " << first.label << " -> " << last.det_return
                          << " at " << last.label);
    CHECK(last.label == 2000);
    CHECK(last.det_return > -10.0);
    CHECK(last.det_return > first.det_return + 8.0);
    CHECK(fs::exists(csro::collect::dataset_path(cfg, dir.path(), 1)));
    CHECK_FALSE(fs::exists(csro::collect::dataset_path(cfg, dir.path(), 0)));
  }
}
