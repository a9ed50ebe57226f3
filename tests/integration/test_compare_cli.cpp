// `csro compare` through the binary, on a short horizon: the report files, the behaviour-policy
// returns from a tiny collection, and the usage errors.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "envs/registry.hpp"
#include "tests/support/cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using csro::test::quote;

const std::string kCheetahQuick = std::string(CSRO_SOURCE_DIR) + "/configs/cheetah_vel_quick.toml";
// a tiny collection: 12 tasks (test tasks 2 6 10), 300-step behaviour agents, checkpoints 100..300
const std::string kTiny =
    " --set env.n_tasks=12 --set env.n_train_tasks=9 --set env.n_eval_tasks=3 --set "
    "collect.total_steps=300"
    " --set collect.seed_steps=100 --set collect.eval_every=100 --set collect.batch_size=32"
    " --set collect.sample_eval_episodes=1 --set 'data.train_epoch=[100, 300, 100]'"
    " --set 'data.eval_epoch=[100, 300, 100]' --set algo.meta_batch=4 --set data.n_trj=1";

// and a tiny meta-training on it: 2 iterations of 3 steps, two 200-step evaluation episodes (the
// second with an inferred z)
const std::string kTinyTraining =
    " --set algo.embedding_batch_size=32 --set algo.batch_size=16 --set algo.num_iterations=2"
    " --set algo.num_train_steps_per_itr=3 --set algo.num_steps_per_eval=400 --set "
    "algo.num_exp_traj_eval=1";

// box2d and the first other backend of the cheetah in this build
std::string backends() {
  for (const auto& info : csro::envs::kEnvInfos)
    if (info.name == "cheetah_vel" && info.backend != "box2d")
      return "box2d," + std::string(info.backend);
  return "";
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE("compare cli: short horizon writes the report and the behaviour policies' returns") {
    const std::string pair = backends();
    REQUIRE(!pair.empty());  // the ODE planar cheetah is always built
    const fs::path collection = csro::test::scratch("compare-collect");
    const auto c = csro::test::run(csro::test::kCsroBinary + " collect " + quote(kCheetahQuick) +
                                   kTiny + " --out " + quote(collection.string()));
    REQUIRE_MESSAGE(c.exit_code == 0, c.output);
    const fs::path out = csro::test::scratch("compare");
    const auto r = csro::test::run(csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) +
                                   kTiny + " --backends " + pair +
                                   " --sequences 1 --horizon 12 --episodes 1 --policy " +
                                   quote(collection.string()) + " --out " + quote(out.string()));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    for (const char* f : {"report.md", "compare.json", "cheetah_vel_divergence_rest.png",
                          "cheetah_vel_divergence_random.png", "cheetah_vel_divergence_random.gp"})
      CHECK_MESSAGE(fs::exists(out / f), f);
    const auto j = nlohmann::json::parse(read(out / "compare.json"));
    CHECK(j["horizon"] == 12);
    CHECK(j["tasks"] == nlohmann::json::array({2, 6, 10}));
    CHECK(j["random"][0]["joint_rms"].size() == 12);
    int trained = 0;
    for (const auto& s : j["returns"]) {
      CHECK(s["episodes"] == 3);
      if (s["policy"] == "trained") ++trained;
    }
    CHECK(trained == 2);  // on both backends
    CHECK(read(out / "report.md").find("| trained |") != std::string::npos);
  }

  TEST_CASE(
      "compare cli: --meta-run meta-tests a finished run on every backend, reproducing its own "
      "results") {
    const std::string pair = backends();
    REQUIRE(!pair.empty());
    const std::string other = pair.substr(pair.find(',') + 1);
    const fs::path run_dir = csro::test::scratch("compare-metarun");
    const auto trained =
        csro::test::run(csro::test::kCsroBinary + " run " + quote(kCheetahQuick) + kTiny +
                        kTinyTraining + " --threads 2 --out " + quote(run_dir.string()));
    REQUIRE_MESSAGE(trained.exit_code == 0, trained.output);
    const fs::path out = csro::test::scratch("compare-transfer");
    // one thread here against the run's two: the evaluation does not depend on it
    const auto r = csro::test::run(
        csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) + kTiny + " --backends " +
        pair + " --sequences 0 --horizon 4 --episodes 0 --threads 1 --meta-run " +
        quote(run_dir.string()) + " --out " + quote(out.string()));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const auto j = nlohmann::json::parse(read(out / "compare.json"));
    const auto results = nlohmann::json::parse(read(run_dir / "results.json"));
    const auto& t = j["transfer"];
    CHECK(t["trained_on"] == "box2d");
    CHECK(t["algo"] == "csro");
    CHECK(t["tasks"] == nlohmann::json::array({2, 6, 10}));
    REQUIRE(t["per_backend"].size() == 2);
    const auto& own = t["per_backend"][0];
    CHECK(own["backend"] == "box2d");
    for (const char* p : {"np_online", "offline", "prior"}) {
      CAPTURE(p);
      CHECK(own[p].get<double>() == results["test_return"][p].get<double>());  // bit for bit
    }
    const auto& moved = t["per_backend"][1];
    CHECK(moved["backend"] == other);
    CHECK(moved["np_online_per_task"].size() == 3);
    CHECK(std::isfinite(moved["np_online"].get<double>()));
    CHECK(j["returns"].empty());  // --episodes 0
    CHECK(read(out / "report.md").find("## Transfer gap") != std::string::npos);

    // a directory that holds no run: one error naming the file it looked for, and no report
    const fs::path bad_out = csro::test::scratch("compare-transfer-bad");
    const auto bad = csro::test::run(
        csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) + kTiny + " --backends " +
        pair + " --sequences 0 --horizon 4 --episodes 0 --meta-run " +
        quote((run_dir / "nothing").string()) + " --out " + quote(bad_out.string()));
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("config.toml") != std::string::npos);
    CHECK(!fs::exists(bad_out / "report.md"));
  }

  TEST_CASE("compare cli: bad backends and the point robot are usage errors") {
    const fs::path out = csro::test::scratch("compare-bad");
    auto r = csro::test::run(csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) +
                             " --backends box2d,bullet --out " + quote(out.string()));
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--backends") != std::string::npos);
    CHECK(r.output.find("bullet") != std::string::npos);
    r = csro::test::run(csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) +
                        " --backends box2d --out " + quote(out.string()));
    CHECK(r.exit_code == 2);
    // the same backend twice would report zero divergence
    r = csro::test::run(csro::test::kCsroBinary + " compare " + quote(kCheetahQuick) +
                        " --backends ode,ode --out " + quote(out.string()));
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("each backend once") != std::string::npos);
    r = csro::test::run(csro::test::kCsroBinary + " compare " +
                        quote(std::string(CSRO_SOURCE_DIR) + "/configs/point_robot_quick.toml") +
                        " --backends box2d,ode --out " + quote(out.string()));
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("env.name") != std::string::npos);
    CHECK_FALSE(fs::exists(out / "report.md"));
  }
}
