// The quick locomotion pipelines (BRAC on) at a reduced step count through the csro binary: the
// cheetah on Box2D and on ODE completes, prints the table, and gives the same bytes with 1 and 2
// threads (2 threads collect two tasks at once: two ODE worlds stepping on two threads); the ODE
// ant and humanoid complete.
#include <filesystem>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "tests/support/cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using csro::test::quote;

// 12 tasks (9 train, test tasks 2 6 10), 300-step behaviour agents, 2 iterations of 3 steps
const std::vector<std::string> kTinyCheetah = {"env.n_tasks=12",
                                               "env.n_train_tasks=9",
                                               "env.n_eval_tasks=3",
                                               "collect.total_steps=300",
                                               "collect.seed_steps=100",
                                               "collect.eval_every=100",
                                               "collect.batch_size=32",
                                               "collect.sample_eval_episodes=1",
                                               "data.train_epoch=[100, 300, 100]",
                                               "data.eval_epoch=[100, 300, 100]",
                                               "data.n_trj=1",
                                               "algo.meta_batch=4",
                                               "algo.embedding_batch_size=32",
                                               "algo.batch_size=16",
                                               "algo.num_iterations=2",
                                               "algo.num_train_steps_per_itr=3",
                                               "algo.num_steps_per_eval=400",
                                               "algo.num_exp_traj_eval=1",
                                               "util.checkpoint_every=1"};

std::string tiny_command(const fs::path& out, int threads,
                         const std::string& config = "cheetah_vel_quick",
                         const std::string& backend = "") {
  std::string cmd = csro::test::kCsroBinary + " run " +
                    quote(std::string(CSRO_SOURCE_DIR) + "/configs/" + config + ".toml") +
                    " --out " + quote(out.string()) + " --threads " + std::to_string(threads);
  if (!backend.empty()) cmd += " --set env.backend=" + backend;
  for (const auto& s : kTinyCheetah) cmd += " --set " + quote(s);
  return cmd;
}

struct Box2d {
  static constexpr const char* kName = "box2d";
};
struct Ode {
  static constexpr const char* kName = "ode";
};

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE_TEMPLATE_DEFINE(
      "cheetah quick pipeline: completes with BRAC - same bytes on 1 and 2 threads" *
          doctest::test_suite("slow"),
      Backend, cheetah_backends) {
    const std::string backend = Backend::kName;
    const fs::path a = csro::test::scratch("cheetah-a-" + backend),
                   b = csro::test::scratch("cheetah-b-" + backend);
    const auto ra = csro::test::run(tiny_command(a, 2, "cheetah_vel_quick", backend));
    INFO(ra.output);
    REQUIRE(ra.exit_code == 0);
    CHECK(ra.output.find("cheetah_vel / csro / seed 0") != std::string::npos);  // the table
    CHECK(fs::exists(a / "results.json"));
    const auto rb = csro::test::run(tiny_command(b, 1, "cheetah_vel_quick", backend));
    INFO(rb.output);
    REQUIRE(rb.exit_code == 0);
    const auto fa = csro::test::fingerprint(a), fb = csro::test::fingerprint(b);
    CHECK(fa.size() > 10);
    CHECK(fa == fb);
  }
  TEST_CASE_TEMPLATE_INVOKE(cheetah_backends, Box2d, Ode);

  TEST_CASE("ode 3d quick pipelines: ant-goal and humanoid-dir complete on 2 threads" *
            doctest::test_suite("slow")) {
    for (const std::string config : {"ant_goal_quick", "humanoid_dir_quick"}) {
      CAPTURE(config);
      const fs::path out = csro::test::scratch(config);
      const auto r = csro::test::run(tiny_command(out, 2, config));
      INFO(r.output);
      REQUIRE(r.exit_code == 0);
      CHECK(r.output.find(" / csro / seed 0") != std::string::npos);
      CHECK(fs::exists(out / "results.json"));
    }
  }
}
