// What the net benchmarks share: the three net shapes, one problem (data and initial weights,
// drawn once), and the two interfaces each implementation (ours, Eigen, libtorch) provides.
//
// A "train step" = forward on the batch, the MSE gradient at the output (2 (y - t) / numel),
// backward through every layer (weight and bias gradients; no input gradient for the first
// layer), one Adam step (lr 3e-4, PyTorch defaults otherwise) on every parameter. Hidden layers
// are ReLU, the output layer is linear.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace csro {
class ThreadPool;
}

namespace csro::perf {

struct NetShape {
  std::string name;
  std::vector<int> widths;  // input, hidden..., output
  int layers() const { return static_cast<int>(widths.size()) - 1; }
  int in() const { return widths.front(); }
  int out() const { return widths.back(); }
};

inline const NetShape kQNet{"q", {46, 256, 256, 256, 1}};
inline const NetShape kPolicyNet{"policy", {40, 256, 256, 256, 12}};
inline const NetShape kEncoderNet{"enc", {47, 200, 200, 200, 40}};
inline constexpr int kActionDim = 6;  // the policy's 12 outputs are mean and log_std
inline constexpr float kLearningRate = 3e-4f;

// 2 * MACs of forward, backward-data (all but the first layer) and backward-weights.
double step_flops(const NetShape& s, int batch);
double forward_flops(const NetShape& s, int batch);

// Row-major data, the same for every implementation.
struct Problem {
  NetShape shape;
  int batch = 0;
  std::vector<float> x;               // batch x in
  std::vector<float> target;          // batch x out
  std::vector<std::vector<float>> w;  // layer l: widths[l] x widths[l+1] (in x out)
  std::vector<std::vector<float>> b;  // layer l: widths[l+1]
};
Problem make_problem(const NetShape& s, int batch, unsigned seed);

class StepRunner {
 public:
  virtual ~StepRunner() = default;
  virtual void step() = 0;  // one full train step
};

// Batch-1 policy forward and a tanh-Gaussian sample (u = mean + exp(clamp(log_std)) * eps,
// a = tanh(u), log-prob), the per-env-step inference.
class ActRunner {
 public:
  virtual ~ActRunner() = default;
  virtual void act() = 0;
};

// Factories: nullptr when the implementation is not available in this build.
std::unique_ptr<StepRunner> make_ours_step(const Problem& p, ThreadPool& pool);
std::unique_ptr<ActRunner> make_ours_act(const Problem& p, ThreadPool& pool);

std::unique_ptr<StepRunner> make_eigen_step(const Problem& p, int threads);
std::unique_ptr<ActRunner> make_eigen_act(const Problem& p, int threads);
int eigen_max_threads();  // 1 without OpenMP

std::unique_ptr<StepRunner> make_torch_step(const Problem& p, int threads);
std::unique_ptr<ActRunner> make_torch_act(const Problem& p, int threads);
std::string torch_version();  // "" when not compiled in

}  // namespace csro::perf
