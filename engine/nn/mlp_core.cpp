#include "engine/nn/mlp_core.hpp"

#include <cmath>
#include <cstring>

#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/profile.hpp"

namespace csro::nn {
namespace {

using profile::Counter;

constexpr std::uint32_t kFormatVersion = 1;

std::string shape_text(std::uint32_t in, std::uint32_t out) {
  return std::to_string(in) + "x" + std::to_string(out);
}

void check_shapes(std::string_view name, std::span<const LayerShape> shapes) {
  auto fail = [&](std::string expected, std::string found) {
    ErrorInfo e;
    e.key = std::string(name);
    e.expected = std::move(expected);
    e.found = std::move(found);
    throw Error(std::move(e));
  };
  if (shapes.empty() || shapes.size() > static_cast<std::size_t>(kMaxLayers))
    fail("1.." + std::to_string(kMaxLayers) + " layers", std::to_string(shapes.size()));
  for (std::size_t l = 0; l < shapes.size(); ++l) {
    if (shapes[l].in <= 0 || shapes[l].out <= 0)
      fail("positive layer sizes", "layer " + std::to_string(l) + " " +
                                       std::to_string(shapes[l].in) + "x" +
                                       std::to_string(shapes[l].out));
    if (l > 0 && shapes[l].in != shapes[l - 1].out)
      fail("layer " + std::to_string(l) + " input " + std::to_string(shapes[l - 1].out),
           std::to_string(shapes[l].in));
  }
}

std::string alloc_name(std::string_view net, std::string_view part, int index = -1) {
  std::string s(net);
  s += '.';
  s += part;
  if (index >= 0) s += std::to_string(index);
  return s;
}

}  // namespace

// ---- tape -------------------------------------------------------------------------------------

TapeCore::TapeCore(Arena& arena, std::string_view name, std::span<const LayerShape> shapes,
                   int max_rows_, TapeMode mode_)
    : max_rows(max_rows_), layers(static_cast<int>(shapes.size())), mode(mode_) {
  check_shapes(name, shapes);
  for (int l = 0; l < layers; ++l) {
    const std::size_t n = static_cast<std::size_t>(max_rows) * shapes[l].out;
    y[l] = arena.alloc<float>(n, alloc_name(name, "y", l));
    if (mode == TapeMode::train) g[l] = arena.alloc<float>(n, alloc_name(name, "g", l));
  }
}

// ---- construction and init --------------------------------------------------------------------

MlpCore::MlpCore(Arena& arena, std::string_view name, std::span<const LayerShape> shapes,
                 const AdamConfig& adam)
    : name_(name), count_(static_cast<int>(shapes.size())), adam_(adam) {
  check_shapes(name, shapes);
  std::size_t off = 0, wt_off = 0;
  for (int l = 0; l < count_; ++l) {
    Layer& L = layer_[l];
    L.shape = shapes[l];
    const std::size_t nw = static_cast<std::size_t>(L.shape.in) * L.shape.out;
    L.w = off;
    off += pad16(nw);
    L.b = off;
    off += pad16(static_cast<std::size_t>(L.shape.out));
    wt_off += pad16(nw);
    tile_cols_[l] = (L.shape.out + kGradCols - 1) / kGradCols;
    tile_start_[l + 1] =
        tile_start_[l] + tile_cols_[l] * ((L.shape.in + kGradRows - 1) / kGradRows);
  }
  block_ = off;
  params_ = arena.alloc_zeroed<float>(block_, alloc_name(name, "params"));
  grads_ = arena.alloc_zeroed<float>(block_, alloc_name(name, "grads"));
  m_ = arena.alloc_zeroed<float>(block_, alloc_name(name, "adam_m"));
  v_ = arena.alloc_zeroed<float>(block_, alloc_name(name, "adam_v"));
  float* wt = arena.alloc_zeroed<float>(wt_off, alloc_name(name, "wt"));
  for (int l = 0; l < count_; ++l) {
    layer_[l].wt = wt;
    wt += pad16(static_cast<std::size_t>(layer_[l].shape.in) * layer_[l].shape.out);
  }
}

void MlpCore::init(Rng& rng, float out_bound) {
  std::memset(params_, 0, block_ * sizeof(float));
  for (int l = 0; l < count_; ++l) {
    const Layer& L = layer_[l];
    const std::size_t nw = static_cast<std::size_t>(L.shape.in) * L.shape.out;
    float* w = params_ + L.w;
    float* b = params_ + L.b;
    if (l + 1 < count_) {
      // rlkit fanin_init: fan_in = weight.size(0) = out_features (spec 2, reproduced quirk)
      const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(L.shape.out)));
      for (std::size_t i = 0; i < nw; ++i) w[i] = rng.uniform(-bound, bound);
      for (int j = 0; j < L.shape.out; ++j) b[j] = 0.1f;
    } else {
      for (std::size_t i = 0; i < nw; ++i) w[i] = rng.uniform(-out_bound, out_bound);
      for (int j = 0; j < L.shape.out; ++j) b[j] = rng.uniform(-out_bound, out_bound);
    }
  }
  zero_grad();
  std::memset(m_, 0, block_ * sizeof(float));
  std::memset(v_, 0, block_ * sizeof(float));
  step_ = 0;
  mark_params_changed();
}

void MlpCore::mark_params_changed() noexcept {
  for (int l = 0; l < count_; ++l) layer_[l].wt_fresh = false;
}

void MlpCore::refresh_wt(int l) noexcept {
  Layer& L = layer_[l];
  if (L.wt_fresh) return;
  kernels::transpose(L.shape.in, L.shape.out, params_ + L.w, L.shape.out, L.wt, L.shape.in);
  L.wt_fresh = true;
}

// ---- forward and backward ---------------------------------------------------------------------

void MlpCore::forward(ThreadPool& pool, const float* x, int rows, TapeCore& tape) noexcept {
  CSRO_ASSERT(tape.layers == count_);
  CSRO_ASSERT(rows >= 0 && rows <= tape.max_rows);
  CSRO_ASSERT(rows == 0 || x != nullptr);
  tape.owner = this;
  tape.x = x;
  tape.rows = rows;
  const kernels::KernelTable& k = kernels::active();
  // one task runs every layer for its rows: rows are independent all the way up
  auto chunk = [&](std::size_t r0, std::size_t r1) {
    const float* in = x + r0 * static_cast<std::size_t>(layer_[0].shape.in);
    for (int l = 0; l < count_; ++l) {
      const Layer& L = layer_[l];
      kernels::GemmArgs g;
      g.m = static_cast<int>(r1 - r0);
      g.n = L.shape.out;
      g.k = L.shape.in;
      g.a = in;
      g.a_row_stride = L.shape.in;
      g.a_col_stride = 1;
      g.b = params_ + L.w;
      g.ldb = L.shape.out;
      g.c = tape.y[l] + r0 * static_cast<std::size_t>(L.shape.out);
      g.ldc = L.shape.out;
      g.bias = params_ + L.b;
      g.act = L.shape.act;
      profile::timed(Counter::gemm_forward, [&] { k.gemm(g); });
      in = g.c;
    }
  };
  pool.parallel_for(static_cast<std::size_t>(rows), kRowChunk, chunk);
}

void MlpCore::backward(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx) noexcept {
  backward_impl(pool, tape, dy, dx, true, nullptr);
}

void MlpCore::backward_input(ThreadPool& pool, TapeCore& tape, const float* dy,
                             float* dx) noexcept {
  backward_impl(pool, tape, dy, dx, false, nullptr);
}

void MlpCore::backward_step(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx) noexcept {
  ++step_;
  const kernels::AdamArgs args = adam_args(adam_, step_);
  backward_impl(pool, tape, dy, dx, true, &args);
  mark_params_changed();
}

void MlpCore::input_gradient_backward(const TapeCore& tape, const float* v, float* rho_a,
                                      float* rho_b) noexcept {
  CSRO_ASSERT(tape.owner == this);
  CSRO_ASSERT(tape.mode == TapeMode::train);
  CSRO_ASSERT(layer_[count_ - 1].shape.out == 1);
  const int rows = tape.rows;
  if (rows == 0) return;
  const kernels::KernelTable& k = kernels::active();
  // dW_l += A^T delta_l, with A = v (l = 0) or rho_{l-1} (rows x in_l)
  auto weight_grad = [&](int l, const float* a) {
    const Layer& L = layer_[l];
    kernels::GemmArgs g;
    g.m = L.shape.in;
    g.n = L.shape.out;
    g.k = rows;
    g.a = a;
    g.a_row_stride = 1;
    g.a_col_stride = L.shape.in;
    g.b = tape.g[l];
    g.ldb = L.shape.out;
    g.c = grads_ + L.w;
    g.ldc = L.shape.out;
    g.accumulate = true;
    profile::timed(Counter::gemm_backward_weights, [&] { k.gemm(g); });
  };
  const float* in = v;
  float* out = rho_a;
  for (int l = 0; l < count_; ++l) {
    weight_grad(l, in);
    if (l == count_ - 1) break;
    // rho_l = (in W_l) * relu'(p_l): the direction carried one layer up
    const Layer& L = layer_[l];
    kernels::GemmArgs g;
    g.m = rows;
    g.n = L.shape.out;
    g.k = L.shape.in;
    g.a = in;
    g.a_row_stride = L.shape.in;
    g.a_col_stride = 1;
    g.b = params_ + L.w;
    g.ldb = L.shape.out;
    g.c = out;
    g.ldc = L.shape.out;
    profile::timed(Counter::gemm_backward_data, [&] { k.gemm(g); });
    const std::size_t n = static_cast<std::size_t>(rows) * L.shape.out;
    profile::timed(Counter::act_bias_backward,
                   [&] { k.act_backward(L.shape.act, n, tape.y[l], out, out); });
    in = out;
    out = out == rho_a ? rho_b : rho_a;
  }
}

void MlpCore::backward_impl(ThreadPool& pool, TapeCore& tape, const float* dy, float* dx,
                            bool weights, const kernels::AdamArgs* adam) noexcept {
  CSRO_ASSERT(tape.owner == this);
  CSRO_ASSERT(tape.mode == TapeMode::train);
  const int rows = tape.rows;
  if (rows == 0) return;
  CSRO_ASSERT(dy != nullptr);
  for (int l = 1; l < count_; ++l) refresh_wt(l);
  if (dx) refresh_wt(0);
  const kernels::KernelTable& k = kernels::active();

  // rows pass, top-down per chunk: G_l = act'(Y_l) * dY_l, then dY_{l-1} = G_l W_l^T
  auto data_chunk = [&](std::size_t r0, std::size_t r1) {
    const int m = static_cast<int>(r1 - r0);
    for (int l = count_ - 1; l >= 0; --l) {
      const Layer& L = layer_[l];
      const std::size_t out = static_cast<std::size_t>(L.shape.out);
      const float* dyl = (l == count_ - 1 ? dy : tape.g[l]) + r0 * out;
      float* gl = tape.g[l] + r0 * out;
      profile::timed(Counter::act_bias_backward, [&] {
        k.act_backward(L.shape.act, static_cast<std::size_t>(m) * out, tape.y[l] + r0 * out, dyl,
                       gl);
      });
      float* dst = l > 0 ? tape.g[l - 1] : dx;
      if (!dst) break;
      kernels::GemmArgs g;
      g.m = m;
      g.n = L.shape.in;
      g.k = L.shape.out;
      g.a = gl;
      g.a_row_stride = L.shape.out;
      g.a_col_stride = 1;
      g.b = L.wt;
      g.ldb = L.shape.in;
      g.c = dst + r0 * static_cast<std::size_t>(L.shape.in);
      g.ldc = L.shape.in;
      profile::timed(Counter::gemm_backward_data, [&] { k.gemm(g); });
    }
  };
  pool.parallel_for(static_cast<std::size_t>(rows), kRowChunk, data_chunk);
  if (!weights) return;

  // weights pass, one task per tile of one layer's dW (rows i0:i1, columns j0:j1):
  //   dW[i0:i1, j0:j1] += X[:, i0:i1]^T G[:, j0:j1]; the tiles with i0 = 0 also do
  //   db[j0:j1] += colsum(G[:, j0:j1]). With `adam`, each tile then takes the Adam step of its
  //   own parameters, whose gradients are complete: no pass of its own over the four blocks, no
  //   barrier of its own, and the gradients still in cache (Adam is elementwise, so the bytes are
  //   adam_step()'s; the padding floats it skips stay zero either way).
  auto weight_tiles = [&](std::size_t t0, std::size_t t1) {
    for (std::size_t t = t0; t < t1; ++t) {
      int l = 0;
      while (static_cast<std::size_t>(tile_start_[l + 1]) <= t) ++l;
      const Layer& L = layer_[l];
      const int tile = static_cast<int>(t) - tile_start_[l];
      const int i0 = tile / tile_cols_[l] * kGradRows;
      const int j0 = tile % tile_cols_[l] * kGradCols;
      const int i1 = i0 + kGradRows < L.shape.in ? i0 + kGradRows : L.shape.in;
      const int j1 = j0 + kGradCols < L.shape.out ? j0 + kGradCols : L.shape.out;
      const float* xl = l == 0 ? tape.x : tape.y[l - 1];
      kernels::GemmArgs g;
      g.m = i1 - i0;
      g.n = j1 - j0;
      g.k = rows;
      g.a = xl + i0;
      g.a_row_stride = 1;
      g.a_col_stride = L.shape.in;
      g.b = tape.g[l] + j0;
      g.ldb = L.shape.out;
      g.c = grads_ + L.w + static_cast<std::size_t>(i0) * L.shape.out + j0;
      g.ldc = L.shape.out;
      g.accumulate = true;
      profile::timed(Counter::gemm_backward_weights, [&] { k.gemm(g); });
      if (i0 == 0)
        profile::timed(Counter::act_bias_backward, [&] {
          k.colsum(rows, j1 - j0, tape.g[l] + j0, L.shape.out, grads_ + L.b + j0, true);
        });
      if (adam) {
        const profile::Scope timed(Counter::adam);
        auto step = [&](std::size_t at) {
          k.adam(static_cast<std::size_t>(j1 - j0), params_ + at, grads_ + at, m_ + at, v_ + at,
                 *adam);
        };
        for (int i = i0; i < i1; ++i) step(L.w + static_cast<std::size_t>(i) * L.shape.out + j0);
        if (i0 == 0) step(L.b + j0);
      }
    }
  };
  pool.parallel_for(static_cast<std::size_t>(tile_start_[count_]), 1, weight_tiles);
}

// ---- optimizer and parameter moves ------------------------------------------------------------

void MlpCore::zero_grad() noexcept {
  std::memset(grads_, 0, block_ * sizeof(float));
}

void MlpCore::adam_step(ThreadPool& pool) noexcept {
  ++step_;
  const kernels::AdamArgs args = adam_args(adam_, step_);
  const kernels::KernelTable& k = kernels::active();
  auto part = [&](std::size_t b, std::size_t e) {
    const profile::Scope timed(Counter::adam);
    k.adam(e - b, params_ + b, grads_ + b, m_ + b, v_ + b, args);
  };
  pool.parallel_for(block_, kParamGrain, part);
  mark_params_changed();
}

void MlpCore::copy_params_from(const MlpCore& source) noexcept {
  CSRO_ASSERT(source.count_ == count_ && source.block_ == block_);
  for (int l = 0; l < count_; ++l)
    CSRO_ASSERT(source.layer_[l].shape.in == layer_[l].shape.in &&
                source.layer_[l].shape.out == layer_[l].shape.out);
  if (&source != this) std::memcpy(params_, source.params_, block_ * sizeof(float));
  mark_params_changed();
}

void MlpCore::polyak_update(ThreadPool& pool, const MlpCore& source, double tau) noexcept {
  CSRO_ASSERT(source.count_ == count_ && source.block_ == block_);
  const float keep = static_cast<float>(1.0 - tau);
  const float take = static_cast<float>(tau);
  const float* s = source.params_;
  float* t = params_;
  // -ffp-contract=off keeps this two products and one sum in every build
  auto part = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) t[i] = t[i] * keep + s[i] * take;
  };
  pool.parallel_for(block_, kParamGrain, part);
  mark_params_changed();
}

// ---- serialisation ----------------------------------------------------------------------------

std::string MlpCore::layer_key(int l) const {
  return name_ + ".layer" + std::to_string(l);
}

std::size_t MlpCore::unpadded_floats() const noexcept {
  std::size_t n = 0;
  for (int l = 0; l < count_; ++l)
    n += static_cast<std::size_t>(layer_[l].shape.in) * layer_[l].shape.out + layer_[l].shape.out;
  return n;
}

void MlpCore::write_header(ByteWriter& out, const char (&tag)[9]) const {
  out.put_chars({tag, 8});
  out.put(kFormatVersion);
  out.put(static_cast<std::uint32_t>(count_));
  for (int l = 0; l < count_; ++l) {
    out.put(static_cast<std::uint32_t>(layer_[l].shape.in));
    out.put(static_cast<std::uint32_t>(layer_[l].shape.out));
  }
}

void MlpCore::read_header(ByteReader& in, const char (&tag)[9]) const {
  auto fail = [&](std::string key, std::string expected, std::string found) {
    ErrorInfo e;
    e.file = in.origin();
    e.key = std::move(key);
    e.expected = std::move(expected);
    e.found = std::move(found);
    throw Error(std::move(e));
  };
  char got[8];
  in.get_bytes(std::as_writable_bytes(std::span(got)));
  if (std::memcmp(got, tag, 8) != 0)
    fail(name_, std::string("section '") + tag + "'", "'" + std::string(got, 8) + "'");
  const auto version = in.get<std::uint32_t>();
  if (version != kFormatVersion)
    fail(name_, "format version " + std::to_string(kFormatVersion), std::to_string(version));
  const auto layers = in.get<std::uint32_t>();
  if (layers != static_cast<std::uint32_t>(count_))
    fail(name_, std::to_string(count_) + " layers", std::to_string(layers) + " layers");
  for (int l = 0; l < count_; ++l) {
    const auto lin = in.get<std::uint32_t>();
    const auto lout = in.get<std::uint32_t>();
    const auto ein = static_cast<std::uint32_t>(layer_[l].shape.in);
    const auto eout = static_cast<std::uint32_t>(layer_[l].shape.out);
    if (lin != ein || lout != eout)
      fail(layer_key(l), shape_text(ein, eout), shape_text(lin, lout));
  }
}

void MlpCore::save_params(std::vector<std::byte>& out) const {
  ByteWriter w(std::move(out));  // appends to what `out` holds
  write_header(w, "csro.mlp");
  for (int l = 0; l < count_; ++l) {
    const Layer& L = layer_[l];
    w.put_array(
        std::span<const float>(params_ + L.w, static_cast<std::size_t>(L.shape.in) * L.shape.out));
    w.put_array(std::span<const float>(params_ + L.b, static_cast<std::size_t>(L.shape.out)));
  }
  out = std::move(w).release();
}

std::size_t MlpCore::load_params(std::span<const std::byte> in, std::string_view source) {
  ByteReader r(in, std::string(source), name_);
  read_header(r, "csro.mlp");
  r.require(unpadded_floats() * sizeof(float));  // all there before anything changes
  for (int l = 0; l < count_; ++l) {
    const Layer& L = layer_[l];
    r.get_array(
        std::span<float>(params_ + L.w, static_cast<std::size_t>(L.shape.in) * L.shape.out));
    r.get_array(std::span<float>(params_ + L.b, static_cast<std::size_t>(L.shape.out)));
  }
  mark_params_changed();
  return r.offset();
}

void MlpCore::save_optimizer(std::vector<std::byte>& out) const {
  ByteWriter w(std::move(out));  // appends to what `out` holds
  write_header(w, "csro.adm");
  w.put(static_cast<std::int64_t>(step_));
  for (const float* block : {m_, v_}) {
    for (int l = 0; l < count_; ++l) {
      const Layer& L = layer_[l];
      w.put_array(
          std::span<const float>(block + L.w, static_cast<std::size_t>(L.shape.in) * L.shape.out));
      w.put_array(std::span<const float>(block + L.b, static_cast<std::size_t>(L.shape.out)));
    }
  }
  out = std::move(w).release();
}

std::size_t MlpCore::load_optimizer(std::span<const std::byte> in, std::string_view source) {
  ByteReader r(in, std::string(source), name_);
  read_header(r, "csro.adm");
  r.require(sizeof(std::int64_t) + 2 * unpadded_floats() * sizeof(float));
  const auto step = r.get<std::int64_t>();
  if (step < 0) {
    ErrorInfo e;
    e.file = std::string(source);
    e.key = name_ + ".step";
    e.expected = "a step count >= 0";
    e.found = std::to_string(step);
    throw Error(std::move(e));
  }
  step_ = step;
  for (float* block : {m_, v_}) {
    for (int l = 0; l < count_; ++l) {
      const Layer& L = layer_[l];
      r.get_array(
          std::span<float>(block + L.w, static_cast<std::size_t>(L.shape.in) * L.shape.out));
      r.get_array(std::span<float>(block + L.b, static_cast<std::size_t>(L.shape.out)));
    }
  }
  return r.offset();
}

}  // namespace csro::nn
