#include "engine/report/pca.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro::report {

Pca2 pca_2d(const std::vector<std::vector<double>>& rows) {
  if (rows.empty() || rows.front().empty())
    throw Error({.expected = "at least one non-empty vector", .found = "none", .message = "PCA"});
  const auto n = static_cast<Eigen::Index>(rows.size());
  const auto d = static_cast<Eigen::Index>(rows.front().size());
  Eigen::MatrixXd x(n, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    if (static_cast<Eigen::Index>(r.size()) != d)
      throw Error({.expected = fmt::format("vectors of {} numbers", d),
                   .found = fmt::format("one of {}", r.size()),
                   .message = "PCA"});
    for (Eigen::Index j = 0; j < d; ++j) x(i, j) = r[static_cast<std::size_t>(j)];
  }
  const Eigen::RowVectorXd mean = x.colwise().mean();
  const Eigen::MatrixXd c = x.rowwise() - mean;
  const Eigen::MatrixXd cov = (c.transpose() * c) / static_cast<double>(n > 1 ? n - 1 : 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);

  Pca2 out;
  out.mean.assign(mean.data(), mean.data() + d);
  out.total_variance = cov.trace();
  for (int k = 0; k < 2; ++k) {
    std::vector<double> v(static_cast<std::size_t>(d), 0.0);
    if (k < d) {
      // eigenvalues come in increasing order
      const Eigen::Index col = d - 1 - k;
      Eigen::VectorXd e = eig.eigenvectors().col(col);
      Eigen::Index big = 0;
      for (Eigen::Index j = 1; j < d; ++j)
        if (std::abs(e(j)) > std::abs(e(big))) big = j;
      if (e(big) < 0) e = -e;
      for (Eigen::Index j = 0; j < d; ++j) v[static_cast<std::size_t>(j)] = e(j);
      out.variance[static_cast<std::size_t>(k)] =
          std::max(0.0, eig.eigenvalues()(col));  // rounding can dip below 0
    }
    out.components[static_cast<std::size_t>(k)] = std::move(v);
  }
  out.projected.resize(rows.size());
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      double dot = 0;
      for (Eigen::Index j = 0; j < d; ++j)
        dot += c(i, j) * out.components[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
      out.projected[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = dot;
    }
  return out;
}

}  // namespace csro::report
