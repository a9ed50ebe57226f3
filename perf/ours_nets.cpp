// Our side of the net benchmarks: engine/nn's Mlp<> with nn::MseTrainStep (zero_grad, forward,
// MSE gradient, backward, Adam), in one arena sized at set-up, on the engine's ThreadPool. The
// batch-1 act is an inference-tape forward plus the tanh-Gaussian kernel, as a policy does per
// env step.
#include <algorithm>
#include <cstring>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"
#include "engine/nn/train_step.hpp"
#include "kernels/kernels.hpp"
#include "perf/nets.hpp"

namespace csro::perf {
namespace {

using kernels::Act;
// every output layer linear, as in the Eigen and torch versions of the same step
using QNet = nn::Mlp<Act::identity, 46, 256, 256, 256, 1>;
using PolicyNet = nn::Mlp<Act::identity, 40, 256, 256, 256, 12>;
using EncoderNet = nn::Mlp<Act::identity, 47, 200, 200, 200, 40>;

template <class Net>
bool shape_matches(const Problem& p) {
  if (p.shape.layers() != Net::kLayers) return false;
  for (int i = 0; i <= Net::kLayers; ++i)
    if (p.shape.widths[static_cast<std::size_t>(i)] != Net::kWidths[static_cast<std::size_t>(i)])
      return false;
  return true;
}

// the problem's initial weights, so every implementation starts from the same parameters
template <class Net>
void load_weights(Net& net, const Problem& p) {
  nn::MlpCore& core = net.core();
  std::span<float> params = core.params();
  for (int l = 0; l < Net::kLayers; ++l) {
    const auto i = static_cast<std::size_t>(l);
    std::copy(p.w[i].begin(), p.w[i].end(),
              params.begin() + static_cast<std::ptrdiff_t>(core.w_offset(l)));
    std::copy(p.b[i].begin(), p.b[i].end(),
              params.begin() + static_cast<std::ptrdiff_t>(core.b_offset(l)));
  }
}

float* arena_copy(Arena& arena, const std::vector<float>& v, const char* what) {
  float* dst = arena.alloc<float>(v.size(), what);
  std::memcpy(dst, v.data(), v.size() * sizeof(float));
  return dst;
}

template <class Net, int MaxRows>
class OursStep final : public StepRunner {
  using Step = nn::MseTrainStep<Net, MaxRows>;

 public:
  static constexpr std::size_t kArenaBytes =
      Net::kArenaBytes + Step::kArenaBytes +
      nn::arena_round(static_cast<std::size_t>(MaxRows) * (Net::kIn + Net::kOut) * sizeof(float)) +
      4 * Arena::kAlign;

  OursStep(const Problem& p, ThreadPool& pool)
      : pool_(pool),
        rows_(p.batch),
        arena_("perf." + p.shape.name, kArenaBytes),
        net_(arena_, p.shape.name),
        step_(arena_, p.shape.name + ".step") {
    load_weights(net_, p);
    x_ = arena_copy(arena_, p.x, "perf.x");
    t_ = arena_copy(arena_, p.target, "perf.target");
  }

  void step() override { sink_ = step_.run(pool_, net_, x_, t_, rows_); }

 private:
  ThreadPool& pool_;
  int rows_;
  Arena arena_;
  Net net_;
  Step step_;
  float* x_ = nullptr;
  float* t_ = nullptr;
  volatile float sink_ = 0.0f;
};

class OursAct final : public ActRunner {
  using Tape = PolicyNet::Tape<1>;

 public:
  static constexpr std::size_t kArenaBytes =
      PolicyNet::kArenaBytes + Tape::arena_bytes(nn::TapeMode::inference) + 8 * Arena::kAlign;

  OursAct(const Problem& p, ThreadPool& pool)
      : pool_(pool),
        arena_("perf.act", kArenaBytes),
        net_(arena_, "policy"),
        tape_(arena_, "policy.act", nn::TapeMode::inference),
        rng_(1, "perf.act", 0) {
    load_weights(net_, p);
    x_ = arena_copy(arena_, p.x, "perf.obs");
    head_ = arena_.alloc<float>(4 * kActionDim, "perf.head");  // log_std, eps, u, a
    logp_ = arena_.alloc<float>(1, "perf.logp");
  }

  void act() override {
    const float* out = net_.forward(pool_, x_, 1, tape_);
    float* log_std = head_;
    float* eps = head_ + kActionDim;
    for (int d = 0; d < kActionDim; ++d) {
      log_std[d] = std::clamp(out[kActionDim + d], -20.0f, 2.0f);
      eps[d] = rng_.normal();
    }
    kernels::active().tanh_gaussian_forward(1, kActionDim, out, log_std, eps,
                                            head_ + 2 * kActionDim, head_ + 3 * kActionDim, logp_);
  }

 private:
  ThreadPool& pool_;
  Arena arena_;
  PolicyNet net_;
  Tape tape_;
  Rng rng_;
  float* x_ = nullptr;
  float* head_ = nullptr;
  float* logp_ = nullptr;
};

}  // namespace

std::unique_ptr<StepRunner> make_ours_step(const Problem& p, ThreadPool& pool) {
  if (shape_matches<QNet>(p) && p.batch <= 256)
    return std::make_unique<OursStep<QNet, 256>>(p, pool);
  if (shape_matches<QNet>(p) && p.batch <= 4096)
    return std::make_unique<OursStep<QNet, 4096>>(p, pool);
  if (shape_matches<PolicyNet>(p) && p.batch <= 256)
    return std::make_unique<OursStep<PolicyNet, 256>>(p, pool);
  if (shape_matches<EncoderNet>(p) && p.batch <= 1024)
    return std::make_unique<OursStep<EncoderNet, 1024>>(p, pool);
  return nullptr;
}

std::unique_ptr<ActRunner> make_ours_act(const Problem& p, ThreadPool& pool) {
  if (!shape_matches<PolicyNet>(p) || p.batch < 1) return nullptr;
  return std::make_unique<OursAct>(p, pool);
}

}  // namespace csro::perf
