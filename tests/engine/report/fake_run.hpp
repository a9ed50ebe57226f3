// Writes a small, well-formed run directory with known numbers, shaped like what `csro run`
// writes (config.toml, results.json, progress.csv, eval.jsonl, trajectories.jsonl and, when
// asked, latents.jsonl), for the report tests. Three test tasks on the goal semicircle, evaluations
// at iterations 0 and 2 (the progress.csv row of iteration 1 has empty return cells), 2 runs per
// protocol, z of 5 numbers.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/data/dataset.hpp"
#include "tests/support/temp_dir.hpp"

namespace csro::test {

struct FakeRun {
  std::string env = "point_robot";
  std::string algo = "csro";
  int seed = 0;
  std::string hash = "0123456789abcdef";
  double np_online = -10, offline = -8, prior = -15;  // final test returns
  bool traces = true;                                 // write trajectories.jsonl
  bool probe = false;                                 // write latents.jsonl
  // config.toml after its `[env]` and `name = ...` lines: more [env] keys, then other tables
  std::string toml;
};

// latents.jsonl: kFakeProbeDraws draws per (task, source); the labels of the "label" lines
inline constexpr int kFakeProbeDraws = 4;
inline const std::vector<int> kFakeLabels = {100, 200};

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

// a probe draw of a task: its offline-protocol z of run 0, plus 0.001 k in dimension 0 (draw k)
// and, for the j-th label, 0.1 j in dimension 1 (j < 0: the "offline" source)
inline std::vector<double> fake_probe_z(const FakeRun& r, int task_slot, int label_index, int k) {
  std::vector<double> z = fake_z(r, task_slot, 1, 0);
  z[0] += 0.001 * k;
  if (label_index >= 0) z[1] += 0.1 * label_index;
  return z;
}

inline void write_fake_run(const std::filesystem::path& dir, const FakeRun& r) {
  using nlohmann::json;
  std::filesystem::create_directories(dir);
  write_bytes(dir / "config.toml",
              fmt::format("# csro resolved config, hash {}\n[env]\nname = \"{}\"\n{}", r.hash,
                          r.env, r.toml));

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

  if (r.probe) {
    std::string probe;
    for (std::size_t t = 0; t < kFakeTasks.size(); ++t)
      for (int j = -1; j < static_cast<int>(kFakeLabels.size()); ++j) {
        json zs = json::array();
        for (int k = 0; k < kFakeProbeDraws; ++k)
          zs.push_back(fake_probe_z(r, static_cast<int>(t), j, k));
        const json line = {
            {"iteration", 2},
            {"task", kFakeTasks[t]},
            {"source", j < 0 ? "offline" : "label"},
            {"label", j < 0 ? json(nullptr) : json(kFakeLabels[static_cast<std::size_t>(j)])},
            {"rows", 20},
            {"z", zs}};
        probe += line.dump() + "\n";
      }
    write_bytes(dir / "latents.jsonl", probe);
  }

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

// A tiny collection for the Data section: hand-placed transitions of one point-robot task with
// goal (1, 0), two per label:
//   label 100: s (0, 0)   a (1, 0)   -> cos 1          (near: |s| < 0.3)
//              s (0, 0.5) a (0, 1)   -> cos -0.5/sqrt(1.25)
//   label 200: s (0.1, 0) a (-1, 0)  -> cos -1         (near)
//              s (0.5, 0) a (0, 0)   -> left out (no direction)
//   label 300: s (0.5, 0.5) a (1, -1) -> cos 1
struct HandTask {
  std::vector<float> obs, act, rew, next;
  std::vector<std::uint8_t> term, tout;
  std::vector<std::int32_t> step;
  csro::TransitionArrays arrays() const { return {obs, act, rew, next, term, tout, step}; }
};
inline HandTask hand_task() {
  HandTask t;
  const float rows[5][4] = {
      {0, 0, 1, 0}, {0, 0.5f, 0, 1}, {0.1f, 0, -1, 0}, {0.5f, 0, 0, 0}, {0.5f, 0.5f, 1, -1}};
  const std::int32_t labels[5] = {100, 100, 200, 200, 300};
  for (int i = 0; i < 5; ++i) {
    t.obs.insert(t.obs.end(), {rows[i][0], rows[i][1]});
    t.act.insert(t.act.end(), {rows[i][2], rows[i][3]});
    t.next.insert(t.next.end(), {rows[i][0], rows[i][1]});
    t.rew.push_back(-1);
    t.term.push_back(i % 2 == 1 || i == 4);  // trajectories of two rows, the last of one
    t.tout.push_back(t.term.back());
    t.step.push_back(labels[i]);
  }
  return t;
}

inline const std::string kCollectCsv =
    "task,label,step,det_return,sample_return_mean\n"
    "0,100,100,-20,nan\n"
    "0,200,200,-10,-12\n"
    "0,300,300,-6,-7\n"
    "1,100,100,-18,nan\n"
    "1,200,200,-12,-14\n"
    "1,300,300,-4,-5\n";

// a collection of 2 point-robot tasks (goals (1, 0) and (-1, 0), the second mirrored) in `dir`
inline void write_collection(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "datasets");
  csro::test::write_bytes(dir / "collect.csv", kCollectCsv);
  for (int task = 0; task < 2; ++task) {
    HandTask t = hand_task();
    if (task == 1)
      for (float* v : {t.obs.data(), t.act.data(), t.next.data()})
        for (std::size_t i = 0; i < t.obs.size(); i += 2) v[i] = -v[i];
    csro::DatasetInfo info;
    info.env_name = "point_robot";
    info.task_index = task;
    info.task_params = {task == 0 ? 1.0f : -1.0f, 0.0f};
    info.obs_dim = 2;
    info.act_dim = 2;
    info.config_hash = "00000000000000cc";
    csro::write_dataset(dir / "datasets" / fmt::format("task_{:02d}.h5", task), info, t.arrays());
  }
}

// the [env]/[algo]/[data] lines of a fake run using a 2-task collection at `data_dir`; `algo`:
// more lines of its [algo] table
inline std::string collection_toml(const std::string& data_dir, const std::string& algo = "") {
  return fmt::format(
      "n_tasks = 2\nn_train_tasks = 1\nn_eval_tasks = 1\n[algo]\nmeta_batch = 1\n{}[data]\ndir = "
      "\"{}\"\ntrain_epoch = [200, 400, 100]\neval_epoch = [300, 400, 100]\n[collect]\nseed_steps "
      "= "
      "100\neval_every = 100\ntotal_steps = 400\n",
      algo, data_dir);
}

}  // namespace csro::test
