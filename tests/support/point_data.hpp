// Offline data for learner tests: random-action point-robot episodes of 20 steps per task.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/rng.hpp"
#include "engine/data/dataset.hpp"
#include "envs/point_robot/point_robot.hpp"

namespace csro::test {

// Random-action point-robot transitions for each of n tasks.
inline std::vector<std::unique_ptr<csro::TaskBuffer>> random_buffers(int n, int episodes) {
  std::vector<std::unique_ptr<csro::TaskBuffer>> out;
  csro::envs::PointRobot env(40);
  for (int task = 0; task < n; ++task) {
    csro::Rng rng(99, "test.data", static_cast<std::uint64_t>(task));
    std::vector<float> obs, act, rew, next;
    std::vector<std::uint8_t> term, tout;
    std::vector<std::int32_t> step;
    env.set_task(task);
    for (int ep = 0; ep < episodes; ++ep) {
      auto o = env.reset({nullptr, nullptr});
      for (int t = 0; t < 20; ++t) {
        csro::envs::PointRobot::Act a(rng.uniform(-1, 1), rng.uniform(-1, 1));
        const auto r = env.step(a);
        obs.insert(obs.end(), o.data(), o.data() + 2);
        act.insert(act.end(), a.data(), a.data() + 2);
        rew.push_back(r.reward);
        next.insert(next.end(), r.obs.data(), r.obs.data() + 2);
        term.push_back(t == 19);
        tout.push_back(t == 19);
        step.push_back(0);
        o = r.obs;
      }
    }
    csro::DatasetInfo info;
    info.env_name = "point_robot";
    info.task_index = task;
    info.obs_dim = 2;
    info.act_dim = 2;
    out.push_back(std::make_unique<csro::TaskBuffer>(
        info, csro::TransitionArrays{obs, act, rew, next, term, tout, step}, "test"));
  }
  return out;
}

inline std::vector<const csro::TaskBuffer*> ptrs(
    const std::vector<std::unique_ptr<csro::TaskBuffer>>& v) {
  std::vector<const csro::TaskBuffer*> out;
  for (const auto& b : v) out.push_back(b.get());
  return out;
}

}  // namespace csro::test
