// The dataset file: one HDF5 file per task, with D4RL's key names (spec 7.2).
//
// File layout (h5py users can read it directly):
//
//   /observations       float32  N x obs_dim
//   /actions            float32  N x act_dim      (normalised [-1, 1] space)
//   /rewards            float32  N
//   /next_observations  float32  N x obs_dim
//   /terminals          uint8    N   1 on the last transition of every stored trajectory,
//                                    time-limit ends included (spec 7.2; D4RL itself leaves
//                                    time-limit ends out, so `terminals & ~timeouts` gives the
//                                    D4RL meaning)
//   /timeouts           uint8    N   1 where a trajectory ended at the time limit
//   /behavior_step      int32    N   the behaviour checkpoint (SAC step label) that acted
//   root attributes: format_version (int32), env_name (string), task_index (int32),
//                    task_params (float32[P], e.g. the goal), obs_dim, act_dim (int32),
//                    config_hash (string),
//                    checksum (string, written last): "sha256:" + the hex SHA-256 of every array
//                    above, then every other attribute in the order listed, each fed as its name,
//                    a NUL byte, its byte length (uint64 little-endian) and its little-endian
//                    bytes. The loader recomputes it, so a flipped bit anywhere in the data is an
//                    error naming the file, not a silently different run.
//
// Writing goes to "<path>.tmp.<pid>.<n>" and is renamed into place after an fsync, so a killed run
// never leaves a half-written file under the final name. Loading validates everything (keys,
// dtypes, ranks, widths, lengths, finiteness, flags, attributes) and throws a csro::Error that
// names the file, the key and what was wrong. HDF5's own error printing is silenced; its innermost
// message is carried in ours. The HDF5 library here is the serial, non-thread-safe build, so every
// HDF5 call runs under one process-wide lock (hdf5_file.hpp). The first 512 bytes are a seal
// checked before HDF5 reads the file (dataset_seal.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "engine/data/dataset_info.hpp"
#include "engine/data/task_buffer.hpp"

namespace csro {

// Validates (as the loader would) and writes one task's dataset atomically. Throws csro::Error
// naming the path: bad arrays (key, expected, found) or I/O failure (exit code 1; no file is left
// under `path` nor under "<path>.tmp.<pid>.<n>").
void write_dataset(const std::filesystem::path& path, const DatasetInfo& info,
                   const TransitionArrays& data);

// What the caller expects of a dataset it loads.
struct DatasetExpect {
  std::int32_t obs_dim = 0;
  std::int32_t act_dim = 0;
  std::string_view config_hash = {};  // empty: not checked
  std::string_view env_name = {};     // empty: not checked
  std::size_t max_rows = 0;           // > 0: keep only the last max_rows transitions, as a ring
                                      // buffer of that capacity would (spec 7.2: 200,000)
};

// Opens, validates everything and loads one task's dataset. Throws csro::Error naming the file,
// the key and the problem: missing file, not HDF5 or truncated, missing key, wrong dtype, rank or
// width, length mismatch between keys, NaN/inf (with the first bad row), bad flags, attribute
// mismatches (format version, env name, config hash).
TaskBuffer load_dataset(const std::filesystem::path& path, const DatasetExpect& expect);

// Reads and checks the attributes only (cheap; e.g. to see whether a resumed run's dataset was
// written by the same config). Throws like load_dataset.
DatasetInfo read_dataset_info(const std::filesystem::path& path);

}  // namespace csro
