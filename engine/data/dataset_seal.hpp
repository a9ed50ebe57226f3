// The seal of a dataset file (internal to engine/data), a whole-file digest HDF5 never parses.
//
// The first kDatasetSealBytes of a dataset file are an HDF5 user block (HDF5 and h5py skip it)
// holding "csro dataset seal 1\nsha256 <hex>\nbytes <N>\n", NUL-padded: the SHA-256 of bytes
// [kDatasetSealBytes, N) and the file's size N. The loader checks it before libhdf5 sees a byte,
// because HDF5 1.10's parser trusts damaged object headers (fuzzing found heap over-reads, a
// use-after-free and a hang inside H5Fopen/H5Aread: tests/fuzz/regressions/README.md).
#pragma once

#include <cstddef>
#include <string>

namespace csro {

inline constexpr std::size_t kDatasetSealBytes = 512;

// Fills the user block of the closed HDF5 file `tmp` (reserved by its creator); errors name
// `file`, the final path.
void write_dataset_seal(const std::string& file, const std::string& tmp);
// Refuses, before HDF5 opens it, a file whose seal is missing or does not match its bytes.
void check_dataset_seal(const std::string& file);

}  // namespace csro
