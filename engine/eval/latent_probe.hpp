// The latent probe behind the report's context-shift meter (issue 15): the z a learner infers
// from offline contexts of one test task, drawn from all of its kept transitions and from one
// behaviour checkpoint label at a time. The first give each task's offline z centroid; the second
// show how much of z follows the behaviour policy rather than the task (CSRO's claim is that
// min-MI drives that share towards 0).
//
// A context is `rows` transitions drawn uniformly with replacement, laid out as the evaluator's
// context rows ([s, a, r] or [s, a, r, s']); the learner infers z from it as at meta-test.
// Choice, written down: rows = algo.num_steps_per_eval, the size of the context an offline run
// of full-length episodes ends with, so the centroids are of the contexts the protocols score.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"

namespace csro::eval {

inline constexpr int kProbeDraws = 16;  // contexts per (task, source)

template <class Agent>
class LatentProbe {
 public:
  static constexpr int S = Agent::Dims::S, A = Agent::Dims::A;
  static constexpr int L = Agent::Dims::L, C = Agent::Dims::C;

  LatentProbe(Agent& agent, ThreadPool& pool, int rows, bool next_obs_in_context)
      : agent_(agent),
        pool_(pool),
        rows_(rows),
        next_obs_(next_obs_in_context),
        context_(static_cast<std::size_t>(rows) * C) {}

  // latents.jsonl's lines for one test task: source "offline" (every kept transition), then
  // source "label" for each behaviour label in increasing order; kProbeDraws z's each.
  std::string lines(const TaskBuffer& data, int iteration, int task, Rng& rng) {
    const TransitionArrays a = data.arrays();
    std::vector<std::int32_t> labels(a.behavior_step.begin(), a.behavior_step.end());
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());

    std::vector<std::uint32_t> pool(data.size());
    for (std::size_t i = 0; i < pool.size(); ++i) pool[i] = static_cast<std::uint32_t>(i);
    std::string out = line(a, pool, iteration, task, nullptr, rng);
    for (std::int32_t label : labels) {
      pool.clear();
      for (std::size_t i = 0; i < data.size(); ++i)
        if (a.behavior_step[i] == label) pool.push_back(static_cast<std::uint32_t>(i));
      out += line(a, pool, iteration, task, &label, rng);
    }
    return out;
  }

 private:
  std::string line(const TransitionArrays& a, const std::vector<std::uint32_t>& pool, int iteration,
                   int task, const std::int32_t* label, Rng& rng) {
    nlohmann::json zs = nlohmann::json::array();
    float z[L];
    for (int d = 0; d < kProbeDraws; ++d) {
      for (int r = 0; r < rows_; ++r) {
        const std::size_t i = pool[rng.below(static_cast<std::uint32_t>(pool.size()))];
        float* row = context_.data() + static_cast<std::size_t>(r) * C;
        std::memcpy(row, &a.observations[i * S], sizeof(float) * S);
        std::memcpy(row + S, &a.actions[i * A], sizeof(float) * A);
        row[S + A] = a.rewards[i];
        if (next_obs_) std::memcpy(row + S + A + 1, &a.next_observations[i * S], sizeof(float) * S);
      }
      agent_.infer_z(pool_, context_.data(), rows_, rng, z);
      zs.push_back(std::vector<float>(z, z + L));
    }
    nlohmann::json j;
    j["iteration"] = iteration;
    j["task"] = task;
    j["source"] = label ? "label" : "offline";
    j["label"] = label ? nlohmann::json(*label) : nlohmann::json(nullptr);
    j["rows"] = rows_;
    j["z"] = std::move(zs);
    return j.dump() + "\n";
  }

  Agent& agent_;
  ThreadPool& pool_;
  int rows_;
  bool next_obs_;
  std::vector<float> context_;
};

}  // namespace csro::eval
