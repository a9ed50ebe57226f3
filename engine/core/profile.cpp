#include "engine/core/profile.hpp"

#include <algorithm>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"

namespace csro::profile {

namespace detail {
constinit thread_local ThreadState t_state{};
}  // namespace detail

namespace {

struct Info {
  std::string_view name, what;
};

// in Counter order
constexpr Info kInfo[kCounters] = {
    {"stage.collect", "behaviour agents and datasets (collect.csv); ~0 when already collected"},
    {"stage.load", "reading the datasets and resuming from the checkpoint"},
    {"stage.learner0", "a staged learner's first stage"},
    {"stage.learner1", "a staged learner's second stage"},
    {"stage.learner2", "a staged learner's third stage"},
    {"stage.learner3", "a staged learner's fourth stage"},
    {"stage.train", "the learner's gradient steps"},
    {"stage.eval", "meta-testing: the three protocols on every test task"},
    {"stage.checkpoint", "writing checkpoints/latest.ckpt"},
    {"env.step", "one env.step (collection and meta-testing)"},
    {"kernel.gemm_forward", "one dense forward gemm"},
    {"kernel.gemm_backward_data", "one gemm of a gradient with respect to a layer's input"},
    {"kernel.gemm_backward_weights", "one gemm of a weight gradient"},
    {"kernel.act_bias_backward", "one activation backward or bias-gradient column sum"},
    {"kernel.adam", "one Adam kernel call (a chunk of a net's parameters)"},
    {"kernel.loss", "one loss function, with the kernels it calls"},
    {"kernel.math", "one math kernel outside the losses (tanh-Gaussian head, tanh, exp)"},
    {"pool.parallel_for", "one parallel region run on more than one thread, whole"},
    {"pool.barrier_wait", "the caller's wait for the other threads at a parallel region's end"},
};

std::atomic<std::uint64_t> g_next_id{1};

}  // namespace

Counter learner_stage(int s) noexcept {
  CSRO_ASSERT(s >= 0 && s < kLearnerStages);
  return static_cast<Counter>(static_cast<int>(Counter::learner_stage0) + s);
}

std::string_view name(Counter c) noexcept {
  const int i = static_cast<int>(c);
  return i < kCounters ? kInfo[i].name : std::string_view("?");
}

std::string_view description(Counter c) noexcept {
  const int i = static_cast<int>(c);
  return i < kCounters ? kInfo[i].what : std::string_view("?");
}

double Snapshot::seconds(Counter c) const noexcept {
  return ticks_per_second > 0
             ? static_cast<double>(tally[static_cast<int>(c)].ticks) / ticks_per_second
             : 0.0;
}

Profile::Profile(bool enabled, int slots)
    : enabled_(enabled),
      id_(g_next_id.fetch_add(1, std::memory_order_relaxed)),
      capacity_(std::max(1, slots)),
      slots_(new Slot[static_cast<std::size_t>(capacity_)]()),
      start_(std::chrono::steady_clock::now()),
      start_ticks_(detail::ticks()) {}

Slot* Profile::claim() noexcept {
  const int i = next_.fetch_add(1, std::memory_order_relaxed);
  if (i >= capacity_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  return &slots_[static_cast<std::size_t>(i)];
}

Snapshot Profile::snapshot() const {
  Snapshot s;
  s.enabled = enabled_;
  const std::uint64_t end_ticks = detail::ticks();
  const auto end = std::chrono::steady_clock::now();
  s.wall_seconds = std::chrono::duration<double>(end - start_).count();
  if (s.wall_seconds > 0 && end_ticks > start_ticks_)
    s.ticks_per_second = static_cast<double>(end_ticks - start_ticks_) / s.wall_seconds;
  s.threads_recorded = std::min(next_.load(std::memory_order_acquire), capacity_);
  s.threads_dropped = dropped_.load(std::memory_order_relaxed);
  for (int i = 0; i < s.threads_recorded; ++i)
    for (int c = 0; c < kCounters; ++c) {
      s.tally[static_cast<std::size_t>(c)].calls +=
          slots_[static_cast<std::size_t>(i)].tally[c].calls;
      s.tally[static_cast<std::size_t>(c)].ticks +=
          slots_[static_cast<std::size_t>(i)].tally[c].ticks;
    }
  return s;
}

void adopt(Profile* p) noexcept {
  detail::ThreadState& t = detail::t_state;
  t.profile = p;
  if (p == nullptr) {
    t.active = nullptr;
    return;
  }
  if (t.cached_id != p->id()) {
    t.cached_id = p->id();
    t.cached_slot = p->claim();
  }
  t.active = t.cached_slot;
}

Bind::Bind(Profile& p) noexcept : saved_(detail::t_state) {
  adopt(p.enabled() ? &p : nullptr);
}

Bind::~Bind() {
  detail::t_state = saved_;
}

bool enabled_by_env() {
  const char* v = std::getenv("CSRO_PROFILE");
  if (v == nullptr || *v == '\0' || std::string_view(v) == "1") return true;
  if (std::string_view(v) == "0") return false;
  throw Error({.key = "CSRO_PROFILE",
               .expected = "0 (profiling counters off) or 1 (on, the default)",
               .found = std::string("'") + v + "'",
               .message = "an environment variable"});
}

std::string to_json(const Snapshot& s, const JsonMeta& meta) {
  nlohmann::ordered_json j;
  j["version"] = 1;
  j["enabled"] = s.enabled;
  j["wall_seconds"] = s.wall_seconds;
  j["threads"] = meta.threads;
  j["kernel_variant"] = meta.kernel_variant;
  j["timer"] = "rdtsc";
  j["ticks_per_second"] = s.ticks_per_second;
  j["threads_recorded"] = s.threads_recorded;
  j["threads_dropped"] = s.threads_dropped;
  nlohmann::ordered_json counters = nlohmann::ordered_json::array();
  if (s.enabled) {
    for (int i = 0; i < kCounters; ++i) {
      const auto c = static_cast<Counter>(i);
      std::string counter_name(name(c));
      const int stage = i - static_cast<int>(Counter::learner_stage0);
      if (stage >= 0 && stage < kLearnerStages) {
        if (stage >= static_cast<int>(meta.learner_stages.size())) continue;
        counter_name = "stage." + meta.learner_stages[static_cast<std::size_t>(stage)];
        for (int k = 0; k < kCounters; ++k)  // a stage called "train" must not clash
          if (name(static_cast<Counter>(k)) == counter_name)
            counter_name = "stage.learner." + meta.learner_stages[static_cast<std::size_t>(stage)];
      }
      const double seconds = s.seconds(c);
      const std::uint64_t calls = s.calls(c);
      nlohmann::ordered_json row;
      row["name"] = counter_name;
      row["calls"] = calls;
      row["seconds"] = seconds;
      row["mean_us"] = calls > 0 ? seconds * 1e6 / static_cast<double>(calls) : 0.0;
      row["share"] = s.wall_seconds > 0 ? seconds / s.wall_seconds : 0.0;
      counters.push_back(std::move(row));
    }
  }
  j["counters"] = std::move(counters);
  return j.dump(2) + "\n";
}

}  // namespace csro::profile
