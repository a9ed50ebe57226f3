// Fixed-size views: sizes live in the types, storage lives in an arena.
//
// Eigen refuses fixed-size objects over EIGEN_STACK_ALLOCATION_LIMIT (128 KiB), and one 256x256
// float weight is 256 KiB. So big tensors are Eigen::Map<Matrix<float, R, C>> with compile-time
// shape over 64-byte aligned arena memory, and small ones (an observation, an action, a latent)
// are plain fixed-size values (Vec<N>). Batches whose row count varies at run time use BatchMap,
// whose column count is compile-time and whose rows are checked against a compile-time maximum.
//
// Storage is row-major (rows = batch axis), matching the kernels' layout; Eigen demands column
// storage for single-column matrices, which has the same memory layout.
#pragma once

#include <Eigen/Core>

#include "engine/core/fatal.hpp"
#include "engine/memory/arena.hpp"

namespace csro {

template <int R, int C>
inline constexpr int kStorage = (C == 1 && R != 1) ? Eigen::ColMajor : Eigen::RowMajor;

template <int R, int C>
using Mat = Eigen::Matrix<float, R, C, kStorage<R, C>>;
template <int N>
using Vec = Eigen::Matrix<float, N, 1>;

template <int R, int C>
using MatMap = Eigen::Map<Mat<R, C>, Eigen::Aligned64>;
template <int R, int C>
using ConstMatMap = Eigen::Map<const Mat<R, C>, Eigen::Aligned64>;

// A compile-time shaped matrix carved from an arena.
template <int R, int C>
MatMap<R, C> alloc_mat(Arena& arena, std::string_view what) {
  static_assert(R > 0 && C > 0, "use BatchMap for run-time row counts");
  return MatMap<R, C>(arena.alloc<float>(static_cast<std::size_t>(R) * C, what));
}
template <int R, int C>
MatMap<R, C> alloc_mat_zeroed(Arena& arena, std::string_view what) {
  return MatMap<R, C>(arena.alloc_zeroed<float>(static_cast<std::size_t>(R) * C, what));
}

// Up to MaxRows rows of C columns; the row count is set per use.
template <int MaxRows, int C>
struct Batch {
  static constexpr int kMaxRows = MaxRows;
  static constexpr int kCols = C;
  // (the maximum stays out of the matrix type: a fixed maximum over Eigen's stack limit would
  // make every temporary of this type fail to compile)
  using Map = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, C, kStorage<Eigen::Dynamic, C>>,
                         Eigen::Aligned64>;

  float* data = nullptr;

  static Batch alloc(Arena& arena, std::string_view what) {
    return Batch{arena.alloc<float>(static_cast<std::size_t>(MaxRows) * C, what)};
  }
  Map view(int rows) const {
    CSRO_ASSERT(rows >= 0 && rows <= MaxRows);
    return Map(data, rows, C);
  }
  float* row(int r) const { return data + static_cast<std::ptrdiff_t>(r) * C; }
};

}  // namespace csro
