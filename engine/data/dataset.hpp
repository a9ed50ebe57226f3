// Offline task datasets: one HDF5 file per task, with D4RL's key names, and the in-memory
// TaskBuffer that meta-training samples from (spec 7.2).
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
// HDF5 call in this module runs under one process-wide lock.
//
// Row-major storage means B sampled rows of width S are exactly a column-major S x B matrix, the
// batch-as-columns layout of the learners (one sample per column, contiguous).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace csro {

class Rng;

// 2: the checksum attribute (version 1 files have none; they are refused, naming the version)
inline constexpr std::int32_t kDatasetFormatVersion = 2;

// The task-level attributes of a dataset file.
struct DatasetInfo {
  std::string env_name;
  std::int32_t task_index = 0;
  std::vector<float> task_params;  // the task's parameters, e.g. the goal (may be empty)
  std::int32_t obs_dim = 0;
  std::int32_t act_dim = 0;
  std::string config_hash;
  std::int32_t format_version = kDatasetFormatVersion;  // the writer always writes the current one
};

// N transitions as borrowed row-major arrays.
struct TransitionArrays {
  std::span<const float> observations;          // N x obs_dim
  std::span<const float> actions;               // N x act_dim
  std::span<const float> rewards;               // N
  std::span<const float> next_observations;     // N x obs_dim
  std::span<const std::uint8_t> terminals;      // N, 0 or 1
  std::span<const std::uint8_t> timeouts;       // N, 0 or 1, only where terminals is 1
  std::span<const std::int32_t> behavior_step;  // N, >= 0
};

// Validates (as the loader would) and writes one task's dataset atomically. Throws csro::Error
// naming the path: bad arrays (key, expected, found) or I/O failure (exit code 1; no file is left
// under `path` nor under "<path>.tmp.<pid>.<n>").
void write_dataset(const std::filesystem::path& path, const DatasetInfo& info,
                   const TransitionArrays& data);

// Collects trajectories in memory, then writes them in one go.
//
//   DatasetBuilder b(info);
//   for each step: b.add(obs, act, r, next_obs, behavior_step);
//   at each episode end: b.end_trajectory(/*time_limit=*/t == max_steps);
//   b.write(path);
class DatasetBuilder {
 public:
  explicit DatasetBuilder(DatasetInfo info);

  // One transition; obs/next_obs have obs_dim values and action act_dim (else csro::Error).
  void add(std::span<const float> obs, std::span<const float> action, float reward,
           std::span<const float> next_obs, std::int32_t behavior_step);
  // Closes the open trajectory: its last transition gets terminal 1 (and timeout 1 when it ended
  // at the time limit). Throws if no transition was added since the last end.
  void end_trajectory(bool time_limit);
  // A whole trajectory of T = rewards.size() transitions, then end_trajectory(time_limit).
  void add_trajectory(std::span<const float> observations, std::span<const float> actions,
                      std::span<const float> rewards, std::span<const float> next_observations,
                      std::int32_t behavior_step, bool time_limit);

  std::size_t size() const noexcept { return rewards_.size(); }
  const DatasetInfo& info() const noexcept { return info_; }
  // Views of what was added so far (valid until the next add).
  TransitionArrays arrays() const noexcept;
  // Throws if a trajectory is still open, then write_dataset(path, info(), arrays()).
  void write(const std::filesystem::path& path) const;

 private:
  DatasetInfo info_;
  std::vector<float> obs_, act_, rewards_, next_obs_;
  std::vector<std::uint8_t> terminals_, timeouts_;
  std::vector<std::int32_t> behavior_step_;
  std::size_t open_ = 0;  // transitions since the last end_trajectory
};

// What the caller expects of a dataset it loads.
struct DatasetExpect {
  std::int32_t obs_dim = 0;
  std::int32_t act_dim = 0;
  std::string_view config_hash = {};  // empty: not checked
  std::string_view env_name = {};     // empty: not checked
  std::size_t max_rows = 0;           // > 0: keep only the last max_rows transitions, as a ring
                                      // buffer of that capacity would (spec 7.2: 200,000)
};

// Where TaskBuffer::sample writes a batch of B rows (all caller-owned, row-major).
struct BatchOut {
  float* observations = nullptr;       // B x obs_dim
  float* actions = nullptr;            // B x act_dim
  float* rewards = nullptr;            // B
  float* next_observations = nullptr;  // B x obs_dim
  float* terminals = nullptr;          // B, 0.0f or 1.0f (ready for 1 - d masks)
  std::uint32_t* rows = nullptr;       // optional: the sampled row indices
};

// One task's transitions, contiguous, immutable after construction.
class TaskBuffer {
 public:
  // Validates and copies (the same checks as the loader); throws csro::Error naming `origin`.
  TaskBuffer(DatasetInfo info, const TransitionArrays& data, const std::string& origin = "memory");

  std::size_t size() const noexcept { return rewards_.size(); }
  std::size_t obs_dim() const noexcept { return static_cast<std::size_t>(info_.obs_dim); }
  std::size_t act_dim() const noexcept { return static_cast<std::size_t>(info_.act_dim); }
  const DatasetInfo& info() const noexcept { return info_; }
  std::span<const float> task_params() const noexcept { return info_.task_params; }
  TransitionArrays arrays() const noexcept;

  // B rows uniformly with replacement (spec 7.2), row i = rng.below(size()), drawn in order.
  // No allocation; the same Rng state gives the same rows. size() > 0 always holds.
  void sample(Rng& rng, std::size_t batch, const BatchOut& out) const noexcept;

 private:
  friend TaskBuffer load_dataset(const std::filesystem::path&, const DatasetExpect&);
  TaskBuffer() = default;

  DatasetInfo info_;
  std::vector<float> obs_, act_, rewards_, next_obs_;
  std::vector<std::uint8_t> terminals_, timeouts_;
  std::vector<std::int32_t> behavior_step_;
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
