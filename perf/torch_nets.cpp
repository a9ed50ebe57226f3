// The libtorch comparison (compiled only when find_package(Torch) succeeds): torch::nn::Linear
// layers with ReLU, torch::mse_loss, torch::optim::Adam, torch::set_num_threads(1|2). The same
// problem (data and initial weights) as the other implementations.
#include <cmath>

#include <torch/torch.h>

#include "perf/nets.hpp"

// Debian's libtorch does its dense products in OpenBLAS, which keeps its own thread count;
// set it too when the symbol is there, so "1 thread" means one thread.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace csro::perf {
namespace {

void set_threads(int threads) {
  torch::set_num_threads(threads);
  if (openblas_set_num_threads) openblas_set_num_threads(threads);
}

torch::Tensor from(const std::vector<float>& v, std::int64_t rows, std::int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}

torch::nn::Sequential make_net(const Problem& p) {
  torch::nn::Sequential net;
  torch::NoGradGuard no_grad;
  for (int l = 0; l < p.shape.layers(); ++l) {
    const auto i = static_cast<std::size_t>(l);
    const int in = p.shape.widths[i], out = p.shape.widths[i + 1];
    torch::nn::Linear lin(in, out);
    // torch keeps W as out x in: ours is in x out
    lin->weight.copy_(from(p.w[i], in, out).t());
    lin->bias.copy_(from(p.b[i], 1, out).view({out}));
    net->push_back(lin);
    if (l + 1 < p.shape.layers()) net->push_back(torch::nn::ReLU());
  }
  return net;
}

class TorchStep final : public StepRunner {
 public:
  TorchStep(const Problem& p, int threads)
      : threads_(threads),
        net_(make_net(p)),
        opt_(net_->parameters(), torch::optim::AdamOptions(kLearningRate)) {
    x_ = from(p.x, p.batch, p.shape.in());
    t_ = from(p.target, p.batch, p.shape.out());
    set_threads(threads_);
  }

  void step() override {
    opt_.zero_grad();
    torch::Tensor loss = torch::mse_loss(net_->forward(x_), t_);
    loss.backward();
    opt_.step();
  }

 private:
  int threads_;
  torch::nn::Sequential net_;
  torch::optim::Adam opt_;
  torch::Tensor x_, t_;
};

class TorchAct final : public ActRunner {
 public:
  TorchAct(const Problem& p, int threads) : threads_(threads), net_(make_net(p)) {
    x_ = from(p.x, 1, p.shape.in());
    set_threads(threads_);
  }

  void act() override {
    torch::NoGradGuard no_grad;
    const torch::Tensor out = net_->forward(x_);
    const torch::Tensor mean = out.narrow(1, 0, kActionDim);
    const torch::Tensor log_std = out.narrow(1, kActionDim, kActionDim).clamp(-20.0, 2.0);
    const torch::Tensor eps = torch::randn({1, kActionDim});
    const torch::Tensor a = torch::tanh(mean + log_std.exp() * eps);
    const torch::Tensor logp =
        (-0.5 * eps * eps - log_std - 0.5 * std::log(2.0 * M_PI) - torch::log(1.0 - a * a + 1e-6))
            .sum(1);
    sink_ = logp.data_ptr<float>()[0] + a.data_ptr<float>()[0];
  }

 private:
  int threads_;
  torch::nn::Sequential net_;
  torch::Tensor x_;
  float sink_ = 0.0f;
};

}  // namespace

std::unique_ptr<StepRunner> make_torch_step(const Problem& p, int threads) {
  return std::make_unique<TorchStep>(p, threads);
}
std::unique_ptr<ActRunner> make_torch_act(const Problem& p, int threads) {
  return std::make_unique<TorchAct>(p, threads);
}
std::string torch_version() {
  return TORCH_VERSION;
}

}  // namespace csro::perf
