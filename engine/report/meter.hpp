// The context-shift meter (issue 15): how well a run's latents z tell its test tasks apart under
// each meta-test protocol, and how much of z follows the behaviour policy instead of the task.
//
// The measures are pure functions of z's (vectors of one width), so each is tested on synthetic
// z's with a known answer; measure_run() applies them to one run's eval.jsonl and latents.jsonl
// at the final iteration. A measure that is undefined for its input (too few tasks or runs, no
// spread, no latents.jsonl) is NaN, which the report prints as "–".
//
// Centroids: c(t) is the mean of task t's "offline"-source z's of latents.jsonl (K contexts drawn
// uniformly from all of the task's kept offline transitions). z_p(t, r) is the z of the last
// episode of evaluation run r of task t under protocol p (eval.jsonl).
#pragma once

#include <array>
#include <vector>

#include "engine/report/run_data.hpp"

namespace csro::report {

using ZVec = std::vector<double>;
// z[t][r]: per test task t (one slot per task, in the centroids' order), the z of each run r
using ZByTask = std::vector<std::vector<ZVec>>;

// The mean of `zs` (n >= 1 vectors of one width).
ZVec centroid(const std::vector<ZVec>& zs);

// Task identification: the fraction of (task, run) pairs whose z is strictly nearer (Euclidean)
// to its own task's centroid than to every other task's. NaN with fewer than 2 tasks or no z.
double identification(const std::vector<ZVec>& centroids, const ZByTask& z);

// Between-task over within-task variance, summed over the latent dimensions: the sample variance
// (denominator T - 1) of the per-task means of z over the T tasks, over the mean over tasks of
// the sample variance (denominator R_t - 1) of each task's R_t runs. NaN with fewer than 2 tasks,
// a task with fewer than 2 runs (num_evals = 1), or no within-task spread at all.
double variance_ratio(const ZByTask& z);

// One task's eta^2: its draws grouped by behaviour label, the between-label sum of squares
// (sum over labels of K_l |mean_l - mean|^2) over the total sum of squares of every draw around
// the task mean; in [0, 1]. NaN with fewer than 2 labels or no spread.
double eta_squared(const std::vector<std::vector<ZVec>>& by_label);

// The behaviour-policy leak: eta_squared per task, mean over the tasks where it is defined; NaN
// when it is defined for none.
double label_leak(const std::vector<std::vector<std::vector<ZVec>>>& by_task_label);

// The mean over (task, run) of |z - c(t)| over the mean distance between distinct task
// centroids. NaN with fewer than 2 tasks, no z, or centroids that all coincide.
double distance_ratio(const std::vector<ZVec>& centroids, const ZByTask& z);

// The meter of one run at its final iteration. identification and distance_ratio need
// latents.jsonl (NaN without it), leak its "label" lines.
struct RunMeter {
  std::array<double, kNumProtocols> identification{}, variance_ratio{}, distance_ratio{};
  double leak = 0;
};
RunMeter measure_run(const Run& run);

}  // namespace csro::report
