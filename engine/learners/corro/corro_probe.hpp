// What CORRO's stages 1 and 2 are asked between updates (stages.csv's probe columns, issue 17):
// how far the CVAE's generated negatives lie from their query, how much its decoder's output
// moves when u changes, how many latent dims its posterior uses, and whether the transition
// encoder tells rows apart. Pure functions over the caller's buffers; nothing allocates.
#pragma once

#include <cmath>
#include <cstddef>

namespace csro::learners::corro_probe {

// The negatives' distance from their query and their spread over u.
struct NegativeGaps {
  double reward_gap = 0;    // mean over queries and negatives of |r~ - r_q|
  double next_obs_gap = 0;  // mean over queries, negatives and dims of |s'~ - s'_q|
  double reward_sd = 0;     // mean over queries of the sd over its negatives of r~
  double next_obs_sd = 0;   // mean over queries and dims of the sd over its negatives of s'~
};

// b queries against their m negatives each, all [s, a, r, s'] rows of width 2S + A + 1; the
// negatives (b * m rows, query-major) share their query's (s, a), with (r~, s'~) generated.
inline NegativeGaps negative_gaps(int b, int m, int S, int A, const float* queries,
                                  const float* negatives) noexcept {
  const int C = 2 * S + A + 1;
  NegativeGaps g;
  for (int i = 0; i < b; ++i) {
    const float* q = queries + static_cast<std::ptrdiff_t>(i) * C;
    const float* ni = negatives + static_cast<std::ptrdiff_t>(i) * m * C;
    // column c of the rows: r at S + A, s' from S + A + 1
    for (int c = S + A; c < C; ++c) {
      double gap = 0, mean = 0;
      for (int k = 0; k < m; ++k) {
        const double v = ni[static_cast<std::ptrdiff_t>(k) * C + c];
        gap += std::fabs(v - q[c]);
        mean += v;
      }
      mean /= m;
      double var = 0;
      for (int k = 0; k < m; ++k) {
        const double e = ni[static_cast<std::ptrdiff_t>(k) * C + c] - mean;
        var += e * e;
      }
      const double sd = m > 1 ? std::sqrt(var / (m - 1)) : 0.0;
      const bool reward = c == S + A;
      (reward ? g.reward_gap : g.next_obs_gap) += gap / m;
      (reward ? g.reward_sd : g.next_obs_sd) += sd;
    }
  }
  g.reward_gap /= b;
  g.reward_sd /= b;
  g.next_obs_gap /= static_cast<double>(b) * S;
  g.next_obs_sd /= static_cast<double>(b) * S;
  return g;
}

// The posterior's active units (Burda et al. 2016, "Importance Weighted Autoencoders" 5.2): the
// latent dims k whose mean m_k(x) varies over the rows x with variance above 0.01; a collapsed
// posterior has none. enc: rows x 2Z (m, then log v).
inline int active_dims(int rows, int z_dim, const float* enc) noexcept {
  int active = 0;
  for (int k = 0; k < z_dim; ++k) {
    double mean = 0;
    for (int r = 0; r < rows; ++r) mean += enc[static_cast<std::ptrdiff_t>(r) * 2 * z_dim + k];
    mean /= rows;
    double var = 0;
    for (int r = 0; r < rows; ++r) {
      const double e = enc[static_cast<std::ptrdiff_t>(r) * 2 * z_dim + k] - mean;
      var += e * e;
    }
    if (rows > 1 && var / (rows - 1) > 0.01) ++active;
  }
  return active;
}

// The mean of a_i . b_{j(i, k)} over i < n and k < per, with b's row j = i * per + k (per
// rows of b for each row of a), for unit embeddings of width L: their mean cosine.
inline double mean_cosine(int n, int per, int L, const float* a, const float* b) noexcept {
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < per; ++k) {
      const float* ai = a + static_cast<std::ptrdiff_t>(i) * L;
      const float* bj = b + (static_cast<std::ptrdiff_t>(i) * per + k) * L;
      double dot = 0;
      for (int d = 0; d < L; ++d) dot += static_cast<double>(ai[d]) * bj[d];
      sum += dot;
    }
  return sum / (static_cast<double>(n) * per);
}

}  // namespace csro::learners::corro_probe
