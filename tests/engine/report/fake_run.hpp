// Writes a small, well-formed run directory with known numbers, shaped like what `csro run`
// writes (config.toml, results.json, progress.csv, eval.jsonl, trajectories.jsonl), for the
// report tests. Three test tasks on the goal semicircle, evaluations at iterations 0 and 2 (the
// progress.csv row of iteration 1 has empty return cells), 2 runs per protocol, z of 5 numbers.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"

namespace csro::test {

struct FakeRun {
  std::string env = "point_robot";
  std::string algo = "csro";
  int seed = 0;
  std::string hash = "0123456789abcdef";
  double np_online = -10, offline = -8, prior = -15;  // final test returns
  bool traces = true;                                 // write trajectories.jsonl
};

inline const std::vector<int> kFakeTasks = {2, 6, 10};
inline const std::vector<double> kFakeAngles = {0.5, 1.6, 2.8};

// z of a task: well separated per task, a little different per algo, protocol and run
inline std::vector<double> fake_z(const FakeRun& r, int task_slot, int protocol, int run) {
  std::vector<double> z(5);
  for (int i = 0; i < 5; ++i)
    z[static_cast<std::size_t>(i)] =
        std::cos(kFakeAngles[static_cast<std::size_t>(task_slot)] * (i + 1)) + 0.05 * protocol +
        0.01 * run + 0.02 * static_cast<double>(r.algo.size()) * i;
  return z;
}

inline void write_fake_run(const std::filesystem::path& dir, const FakeRun& r) {
  using nlohmann::json;
  std::filesystem::create_directories(dir);
  write_bytes(
      dir / "config.toml",
      fmt::format("# csro resolved config, hash {}\n[env]\nname = \"{}\"\n", r.hash, r.env));

  const double finals[3] = {r.np_online, r.offline, r.prior};
  const char* names[3] = {"np_online", "offline", "prior"};
  json per_task = json::array();
  for (std::size_t t = 0; t < kFakeTasks.size(); ++t) {
    json task = {{"task", kFakeTasks[t]},
                 {"task_params", {std::cos(kFakeAngles[t]), std::sin(kFakeAngles[t])}}};
    // -1, 0, +1 around the mean, so the task mean is the test return
    for (int p = 0; p < 3; ++p) task[names[p]] = finals[p] + static_cast<double>(t) - 1.0;
    per_task.push_back(task);
  }
  const json results = {
      {"env", r.env},
      {"algo", r.algo},
      {"seed", r.seed},
      {"config_hash", r.hash},
      {"iteration", 2},
      {"test_return", {{"np_online", r.np_online}, {"offline", r.offline}, {"prior", r.prior}}},
      {"per_task", per_task},
      {"wall_seconds", 3.0 + 2 * r.seed},
      {"stage_seconds", {{"collect", 1.0 + r.seed}, {"train_eval", 2.0 + r.seed}}}};
  write_bytes(dir / "results.json", results.dump(2) + "\n");

  // returns climb by 2 per evaluation to the final values; iteration 1 is not evaluated
  std::string csv =
      "Epoch,Number of train steps total,Average_NpOnlineReturn_all_test_tasks,"
      "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks,QF Loss\n";
  csv += fmt::format("0,10,{},{},{},1.5\n", r.np_online - 2, r.offline - 2, r.prior - 2);
  csv += "1,20,,,,1.25\n";
  csv += fmt::format("2,30,{},{},{},1.0\n", r.np_online, r.offline, r.prior);
  write_bytes(dir / "progress.csv", csv);

  std::string eval;
  for (int it : {0, 2})
    for (std::size_t t = 0; t < kFakeTasks.size(); ++t)
      for (int p = 0; p < 3; ++p)
        for (int run = 0; run < 2; ++run) {
          json eps = json::array();
          eps.push_back({{"return", -20.0}, {"length", 20}, {"z", std::vector<double>(5, 0.0)}});
          // the last iteration's z differs from the first's, so a test can tell which was read
          std::vector<double> z = fake_z(r, static_cast<int>(t), p, run);
          if (it == 0)
            for (double& v : z) v += 100;
          eps.push_back({{"return", finals[p]}, {"length", 20}, {"z", z}});
          const json line = {{"iteration", it}, {"task", kFakeTasks[t]}, {"protocol", names[p]},
                             {"run", run},      {"score", finals[p]},    {"episodes", eps}};
          eval += line.dump() + "\n";
        }
  write_bytes(dir / "eval.jsonl", eval);

  if (!r.traces) return;
  std::string traces;
  for (std::size_t t = 0; t < kFakeTasks.size(); ++t) {
    const double gx = std::cos(kFakeAngles[t]), gy = std::sin(kFakeAngles[t]);
    json rnd = json::array(), pol = json::array(), trj = json::array();
    for (int i = 0; i < 8; ++i) {
      rnd.push_back({0.05 * i - 0.2, 0.03 * (i % 3)});
      pol.push_back({gx * 0.1 * i, gy * 0.1 * i + 0.02});
    }
    for (int i = 0; i <= 6; ++i) trj.push_back({gx * i / 6.0, gy * i / 6.0});
    const json line = {{"task", kFakeTasks[t]},
                       {"task_params", {gx, gy}},
                       {"random_steps", 8},
                       {"random_context", rnd},
                       {"policy_context", pol},
                       {"trajectory", trj},
                       {"return", r.np_online + static_cast<double>(t) - 1.0},
                       {"z", fake_z(r, static_cast<int>(t), 0, 0)}};
    traces += line.dump() + "\n";
  }
  write_bytes(dir / "trajectories.jsonl", traces);
}

// The 2 algos x 2 seeds of the report tests, in `root`/<algo>-seed<S>/ as a sweep lays them out.
// csro:  np_online -10, -12  offline -8, -9   prior -15, -15  -> gap 2, 3
// focal: np_online -14, -16  offline -9, -10  prior -15, -15  -> gap 5, 6
inline void write_fake_sweep(const std::filesystem::path& root) {
  const double np[2][2] = {{-10, -12}, {-14, -16}}, off[2][2] = {{-8, -9}, {-9, -10}};
  const char* algos[2] = {"csro", "focal"};
  for (int a = 0; a < 2; ++a)
    for (int s = 0; s < 2; ++s) {
      FakeRun r;
      r.algo = algos[a];
      r.seed = s;
      r.hash = fmt::format("{:016x}", 0xabc0 + a * 16 + s);
      r.np_online = np[a][s];
      r.offline = off[a][s];
      r.prior = -15;
      write_fake_run(root / fmt::format("point_robot-{}-seed{}", r.algo, s), r);
    }
}

}  // namespace csro::test
