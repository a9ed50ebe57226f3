// The baseline: the same train step written the straightforward way with plain Eigen dynamic
// matrices. Fair means: row-major like our data, noalias() on every product, every matrix
// pre-sized at set-up so a step allocates nothing beyond what Eigen does internally, Eigen's own
// OpenMP threading for the 2-thread figures, and this TU compiled with -march=native
// (CSRO_PERF_NATIVE) because Eigen picks its vector width at compile time.
#include <cmath>
#include <random>

#include <Eigen/Core>

#include "perf/nets.hpp"

namespace csro::perf {
namespace {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowVec = Eigen::Matrix<float, 1, Eigen::Dynamic>;

struct Layer {
  Mat w, gw, mw, vw;
  RowVec b, gb, mb, vb;
  Mat y;   // output after activation
  Mat dz;  // gradient at the pre-activation
};

struct AdamState {
  int t = 0;
  float step_size = 0.0f, sqrt_bc2 = 1.0f;
  void next() {
    ++t;
    const double b1 = 0.9, b2 = 0.999;
    step_size = static_cast<float>(kLearningRate / (1.0 - std::pow(b1, t)));
    sqrt_bc2 = static_cast<float>(std::sqrt(1.0 - std::pow(b2, t)));
  }
};

template <class P, class G>
void adam(P& p, const G& g, P& m, P& v, const AdamState& s) {
  constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
  m.array() = b1 * m.array() + (1.0f - b1) * g.array();
  v.array() = b2 * v.array() + ((1.0f - b2) * g.array()) * g.array();
  p.array() -= s.step_size * (m.array() / (v.array().sqrt() / s.sqrt_bc2 + eps));
}

void set_threads(int threads) {
#if defined(CSRO_PERF_HAVE_OPENMP)
  Eigen::setNbThreads(threads);
#else
  (void)threads;
#endif
}

std::vector<Layer> make_layers(const Problem& p, int rows) {
  std::vector<Layer> layers(static_cast<std::size_t>(p.shape.layers()));
  for (int l = 0; l < p.shape.layers(); ++l) {
    const int in = p.shape.widths[static_cast<std::size_t>(l)];
    const int out = p.shape.widths[static_cast<std::size_t>(l) + 1];
    Layer& L = layers[static_cast<std::size_t>(l)];
    L.w = Eigen::Map<const Mat>(p.w[static_cast<std::size_t>(l)].data(), in, out);
    L.b = Eigen::Map<const RowVec>(p.b[static_cast<std::size_t>(l)].data(), out);
    L.gw = Mat::Zero(in, out);
    L.mw = Mat::Zero(in, out);
    L.vw = Mat::Zero(in, out);
    L.gb = RowVec::Zero(out);
    L.mb = RowVec::Zero(out);
    L.vb = RowVec::Zero(out);
    L.y = Mat::Zero(rows, out);
    L.dz = Mat::Zero(rows, out);
  }
  return layers;
}

class EigenStep final : public StepRunner {
 public:
  EigenStep(const Problem& p, int threads) : threads_(threads) {
    x_ = Eigen::Map<const Mat>(p.x.data(), p.batch, p.shape.in());
    t_ = Eigen::Map<const Mat>(p.target.data(), p.batch, p.shape.out());
    layers_ = make_layers(p, p.batch);
    set_threads(threads_);
  }

  void step() override {
    set_threads(threads_);
    const int n = static_cast<int>(layers_.size());
    // forward
    for (int l = 0; l < n; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      const Mat& in = l == 0 ? x_ : layers_[static_cast<std::size_t>(l) - 1].y;
      L.y.noalias() = in * L.w;
      L.y.rowwise() += L.b;
      if (l + 1 < n) L.y = L.y.cwiseMax(0.0f);
    }
    // MSE gradient at the output
    Layer& last = layers_.back();
    last.dz = (last.y - t_) * (2.0f / static_cast<float>(last.y.size()));
    // backward
    for (int l = n - 1; l >= 0; --l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      const Mat& in = l == 0 ? x_ : layers_[static_cast<std::size_t>(l) - 1].y;
      L.gw.noalias() = in.transpose() * L.dz;
      L.gb = L.dz.colwise().sum();
      if (l > 0) {
        Layer& prev = layers_[static_cast<std::size_t>(l) - 1];
        prev.dz.noalias() = L.dz * L.w.transpose();
        prev.dz = (prev.y.array() > 0.0f).select(prev.dz, 0.0f);
      }
    }
    // Adam
    adam_.next();
    for (Layer& L : layers_) {
      adam(L.w, L.gw, L.mw, L.vw, adam_);
      adam(L.b, L.gb, L.mb, L.vb, adam_);
    }
  }

 private:
  int threads_;
  Mat x_, t_;
  std::vector<Layer> layers_;
  AdamState adam_;
};

class EigenAct final : public ActRunner {
 public:
  EigenAct(const Problem& p, int threads) : threads_(threads), rng_(12345) {
    x_ = Eigen::Map<const RowVec>(p.x.data(), p.shape.in());
    layers_ = make_layers(p, 1);
    eps_ = RowVec::Zero(kActionDim);
    a_ = RowVec::Zero(kActionDim);
    set_threads(threads_);
  }

  void act() override {
    set_threads(threads_);
    const int n = static_cast<int>(layers_.size());
    for (int l = 0; l < n; ++l) {
      Layer& L = layers_[static_cast<std::size_t>(l)];
      const Mat& in = l == 0 ? x_ : layers_[static_cast<std::size_t>(l) - 1].y;
      L.y.noalias() = in * L.w;
      L.y += L.b;
      if (l + 1 < n) L.y = L.y.cwiseMax(0.0f);
    }
    const Mat& out = layers_.back().y;
    const auto mean = out.leftCols(kActionDim);
    const auto log_std = out.rightCols(kActionDim).array().max(-20.0f).min(2.0f);
    for (int d = 0; d < kActionDim; ++d) eps_[d] = normal_(rng_);
    a_ = (mean.array() + log_std.exp() * eps_.array()).tanh().matrix();
    logp_ = (-0.5f * eps_.array().square() - log_std - 0.5f * std::log(2.0f * 3.14159265f) -
             (1.0f - a_.array().square() + 1e-6f).log())
                .sum();
    asm volatile("" : : "g"(&logp_), "g"(a_.data()) : "memory");
  }

 private:
  int threads_;
  Mat x_;
  std::vector<Layer> layers_;
  RowVec eps_, a_;
  float logp_ = 0.0f;
  std::mt19937 rng_;
  std::normal_distribution<float> normal_;
};

}  // namespace

std::unique_ptr<StepRunner> make_eigen_step(const Problem& p, int threads) {
  if (threads > eigen_max_threads()) return nullptr;
  return std::make_unique<EigenStep>(p, threads);
}
std::unique_ptr<ActRunner> make_eigen_act(const Problem& p, int threads) {
  if (threads > eigen_max_threads()) return nullptr;
  return std::make_unique<EigenAct>(p, threads);
}
int eigen_max_threads() {
#if defined(CSRO_PERF_HAVE_OPENMP)
  return 64;
#else
  return 1;
#endif
}

}  // namespace csro::perf
