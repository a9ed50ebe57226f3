#include "engine/config/checks.hpp"

#include <cstdint>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/config/value_text.hpp"

namespace csro::config {
namespace {

class Checks {
 public:
  Checks(const Config& config, const Origins& origins, const std::string& main_file)
      : config_(config), origins_(origins), main_file_(main_file) {}

  void run() const {
    const EnvConfig& e = config_.env;
    const AlgoConfig& a = config_.algo;
    const DataConfig& d = config_.data;
    const CollectConfig& c = config_.collect;

    if (e.n_train_tasks + e.n_eval_tasks > e.n_tasks)
      reject("env.n_train_tasks", "train and test tasks do not fit in env.n_tasks",
             fmt::format("n_train_tasks + n_eval_tasks <= n_tasks ({})", e.n_tasks),
             fmt::format("{} + {}", e.n_train_tasks, e.n_eval_tasks));
    if (!a.mb_replace && a.meta_batch > e.n_train_tasks)
      reject("algo.meta_batch", "meta-batch tasks are drawn without replacement",
             fmt::format("at most env.n_train_tasks ({}) unless algo.mb_replace", e.n_train_tasks),
             std::to_string(a.meta_batch));
    if (a.alpha_init > a.alpha_max)
      reject("algo.alpha_init", "alpha starts above its clip",
             fmt::format("at most algo.alpha_max ({})", format_real(a.alpha_max)),
             format_real(a.alpha_init));
    if (a.np_random_steps > a.num_steps_per_eval)
      reject("algo.np_random_steps", "more random steps than the meta-test run has",
             fmt::format("-1 or at most algo.num_steps_per_eval ({})", a.num_steps_per_eval),
             std::to_string(a.np_random_steps));
    // np_online and prior first infer z once K * P evaluation steps are done and stop at E: with
    // K * P >= E no scored episode of theirs is played with an inferred z, only with z = 0
    if (static_cast<std::int64_t>(a.num_exp_traj_eval) * e.max_path_length >= a.num_steps_per_eval)
      reject("algo.num_exp_traj_eval",
             "no np_online or prior episode would be played with an inferred z",
             fmt::format("num_exp_traj_eval * env.max_path_length < algo.num_steps_per_eval ({})",
                         a.num_steps_per_eval),
             fmt::format("{} * {}", a.num_exp_traj_eval, e.max_path_length));
    if (c.seed_steps >= c.total_steps)
      reject("collect.seed_steps", "no learning steps left after the random phase",
             fmt::format("less than collect.total_steps ({})", c.total_steps),
             std::to_string(c.seed_steps));
    if (c.log_std_min >= c.log_std_max)
      reject("collect.log_std_min", "empty log-std range",
             fmt::format("less than collect.log_std_max ({})", format_real(c.log_std_max)),
             format_real(c.log_std_min));
    check_epochs("data.train_epoch", d.train_epoch);
    check_epochs("data.eval_epoch", d.eval_epoch);
    const int written = d.sample ? c.sample_eval_episodes : c.det_eval_episodes;
    if (d.n_trj > written)
      reject("data.n_trj", "more trajectories per checkpoint than collection writes",
             fmt::format("at most collect.{} ({})",
                         d.sample ? "sample_eval_episodes" : "det_eval_episodes", written),
             std::to_string(d.n_trj));
  }

 private:
  // A failure is reported where `key` was last set (or at the top file if it still holds its
  // built-in default).
  [[noreturn]] void reject(const std::string& key, std::string message, std::string expected,
                           std::string found) const {
    Where w{main_file_, 0, 0, {}};
    if (auto it = origins_.find(key); it != origins_.end())
      w = it->second;
    else
      message += " (built-in default)";
    fail(w, key, std::move(message), std::move(expected), std::move(found));
  }

  void check_epochs(const std::string& key, const std::vector<std::int64_t>& r) const {
    const std::int64_t start = r[0], stop = r[1], step = r[2];
    const std::string found = fmt::format("[{}, {}, {}]", start, stop, step);
    if (step < 1 || start >= stop)
      reject(key, "empty checkpoint range", "[start, stop, step) with start < stop and step >= 1",
             found);
    const CollectConfig& c = config_.collect;
    // the labels are start + k*step < stop; checked in closed form (a range may be huge)
    const std::int64_t last = start + (stop - 1 - start) / step * step;
    std::int64_t bad = -1;
    if (start % c.eval_every != 0 || start < c.seed_steps || start >= c.total_steps)
      bad = start;
    else if (last > start && step % c.eval_every != 0)
      bad = start + step;
    else if (last >= c.total_steps)
      bad = last;
    if (bad >= 0)
      reject(key, fmt::format("checkpoint {} is never written by the collection schedule", bad),
             fmt::format("labels that are multiples of collect.eval_every ({}) in "
                         "[collect.seed_steps, collect.total_steps) = [{}, {})",
                         c.eval_every, c.seed_steps, c.total_steps),
             found);
  }

  const Config& config_;
  const Origins& origins_;
  const std::string& main_file_;
};

}  // namespace

void resolve_derived(Config& config) {
  AlgoConfig& a = config.algo;
  if (a.np_random_steps == -1) a.np_random_steps = a.num_steps_per_eval / 2;  // code's t_r
}

void check_cross_keys(const Config& config, const Origins& origins, const std::string& main_file) {
  Checks(config, origins, main_file).run();
}

}  // namespace csro::config
