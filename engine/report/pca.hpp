// Principal component analysis to two dimensions, for plotting latent vectors z.
//
// The covariance is the sample covariance (denominator n - 1; n when there is one row) of the
// mean-centred rows; its eigenvectors come from Eigen's SelfAdjointEigenSolver, sorted by
// decreasing eigenvalue. Sign convention, so the plot is the same on every run and machine: each
// component's entry of largest magnitude is positive (on an exact tie, the first such entry).
// Components of equal eigenvalues are not unique; then only the sign rule is guaranteed.
#pragma once

#include <array>
#include <vector>

namespace csro::report {

struct Pca2 {
  std::vector<double> mean;                       // d
  std::array<std::vector<double>, 2> components;  // unit vectors of length d (0 beyond rank)
  std::array<double, 2> variance{};               // eigenvalues along each component
  double total_variance = 0;                      // trace of the covariance
  std::vector<std::array<double, 2>> projected;   // per row: (row - mean) . component
};

// `rows`: n >= 1 rows of the same length d >= 1. Throws csro::Error otherwise.
Pca2 pca_2d(const std::vector<std::vector<double>>& rows);

}  // namespace csro::report
