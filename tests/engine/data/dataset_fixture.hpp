// A small point-robot dataset whose every value tells where it came from, shared by the dataset
// file and task buffer tests.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/data/dataset_builder.hpp"
#include "engine/data/dataset_file.hpp"
#include "engine/data/dataset_info.hpp"

namespace csro::test {

using csro::DatasetBuilder;
using csro::DatasetExpect;
using csro::DatasetInfo;

inline constexpr int kS = 2;  // point robot sizes
inline constexpr int kA = 2;

inline DatasetInfo point_info() {
  DatasetInfo info;
  info.env_name = "point_robot";
  info.task_index = 3;
  info.task_params = {0.5f, 0.8660254f};  // the goal
  info.obs_dim = kS;
  info.act_dim = kA;
  info.config_hash = "cfg-0f1e2d";
  return info;
}

// value of field f, row i, column j: distinct everywhere so a mix-up shows
inline float value(int f, std::size_t i, std::size_t j) {
  return static_cast<float>(f) * 1000.0f + static_cast<float>(i) + 0.125f * static_cast<float>(j);
}

// three trajectories: 5 steps (early end), 4 steps (time limit), 3 steps (time limit)
inline DatasetBuilder point_builder(const DatasetInfo& info = point_info()) {
  DatasetBuilder b(info);
  std::size_t row = 0;
  const int lengths[3] = {5, 4, 3};
  for (int t = 0; t < 3; ++t) {
    for (int k = 0; k < lengths[t]; ++k, ++row) {
      std::vector<float> obs(static_cast<std::size_t>(info.obs_dim)),
          act(static_cast<std::size_t>(info.act_dim));
      std::vector<float> next(obs.size());
      for (std::size_t j = 0; j < obs.size(); ++j) {
        obs[j] = value(0, row, j);
        next[j] = value(3, row, j);
      }
      for (std::size_t j = 0; j < act.size(); ++j) act[j] = value(1, row, j);
      b.add(obs, act, value(2, row, 0), next, 2000 + 200 * t);
    }
    b.end_trajectory(/*time_limit=*/t > 0);
  }
  return b;
}

inline DatasetExpect point_expect() {
  DatasetExpect e;
  e.obs_dim = kS;
  e.act_dim = kA;
  return e;
}

}  // namespace csro::test
