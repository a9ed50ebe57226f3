#include "engine/rl/sac_behavior.hpp"

#include <algorithm>
#include <cstring>

#include <Eigen/Dense>
#include <Eigen/QR>

#include "engine/core/error.hpp"

namespace csro::rl {

namespace {

std::string compiled_widths() {
  std::string out;
  for (int w : kSacHiddenWidths) {
    if (!out.empty()) out += ", ";
    out += std::to_string(w);
  }
  return out;
}

}  // namespace

void check_sac_shape(const config::CollectConfig& c) {
  if (std::find(std::begin(kSacHiddenWidths), std::end(kSacHiddenWidths), c.hidden_size) ==
      std::end(kSacHiddenWidths)) {
    ErrorInfo info;
    info.key = "collect.hidden_size";
    info.expected = "one of the compiled widths " + compiled_widths();
    info.found = std::to_string(c.hidden_size);
    info.message = "SAC behaviour nets are compiled for fixed widths";
    throw Error(info);
  }
  if (c.hidden_layers != kSacHiddenLayers) {
    ErrorInfo info;
    info.key = "collect.hidden_layers";
    info.expected = std::to_string(kSacHiddenLayers) + " (the compiled pytorch_sac depth)";
    info.found = std::to_string(c.hidden_layers);
    throw Error(info);
  }
}

void orthogonal_init(nn::MlpCore& net, Rng& rng) {
  std::span<float> p = net.params();
  std::fill(p.begin(), p.end(), 0.0f);
  for (int l = 0; l < net.layers(); ++l) {
    const int in = net.shape(l).in, out = net.shape(l).out;
    // torch's weight is out x in; orthogonal_ factors it, or its transpose when it is wide
    Eigen::MatrixXd w(out, in);
    for (int i = 0; i < out; ++i)
      for (int j = 0; j < in; ++j) w(i, j) = static_cast<double>(rng.normal());
    const bool wide = out < in;
    const Eigen::MatrixXd m = wide ? Eigen::MatrixXd(w.transpose()) : w;
    const Eigen::Index rows = m.rows(), cols = m.cols();  // rows >= cols
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
    const auto diag = qr.matrixQR().diagonal();
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double d = diag(j);
      const double sign = d > 0 ? 1.0 : (d < 0 ? -1.0 : 0.0);
      q.col(j) *= sign;
    }
    const Eigen::MatrixXd wt = wide ? Eigen::MatrixXd(q.transpose()) : q;  // out x in
    float* dst = p.data() + net.w_offset(l);  // ours: in x out, row-major
    for (int i = 0; i < in; ++i)
      for (int j = 0; j < out; ++j)
        dst[static_cast<std::size_t>(i) * out + j] = static_cast<float>(wt(j, i));
  }
  std::span<float> g = net.grads();
  std::fill(g.begin(), g.end(), 0.0f);
}

double dense_flops(std::span<const nn::LayerShape> shapes, int rows, Pass pass) noexcept {
  double f = 0.0;
  for (std::size_t l = 0; l < shapes.size(); ++l) {
    const double one = 2.0 * rows * shapes[l].in * shapes[l].out;
    f += one;                                             // forward
    if (pass == Pass::train) f += l > 0 ? 2 * one : one;  // dW, and dX above the first layer
    if (pass == Pass::input_gradient) f += one;           // dX
  }
  return f;
}

}  // namespace csro::rl
