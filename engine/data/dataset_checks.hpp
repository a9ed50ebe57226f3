// The content rules of a task's dataset (internal to engine/data), shared by the writer, the
// loader, DatasetBuilder and TaskBuffer so that whatever one accepts the others accept. Each
// failure is a csro::Error naming `file` (or the origin, e.g. "dataset builder"), the key and,
// for values, the first bad row.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include <fmt/format.h>

#include "engine/data/dataset_error.hpp"
#include "engine/data/dataset_info.hpp"

namespace csro {

// v holds rows x width values.
template <class T>
void check_value_count(const std::string& file, const char* key, std::span<const T> v,
                       std::size_t rows, std::size_t width) {
  if (v.size() != rows * width) {
    throw_dataset_error(file, key, "wrong size",
                        width == 1 ? fmt::format("{} values (one per transition)", rows)
                                   : fmt::format("{} x {} = {} values", rows, width, rows * width),
                        fmt::format("{}", v.size()));
  }
}

// Every value finite; `width` columns per row for the message.
void check_finite_values(const std::string& file, const char* key, std::span<const float> v,
                         std::size_t width);
// Flags 0 or 1, timeouts only on terminals, the last row terminal, behavior_step >= 0.
void check_transition_flags(const std::string& file, const TransitionArrays& d);
// obs_dim and act_dim >= 1, task_index >= 0, finite task_params.
void check_dataset_info(const std::string& file, const DatasetInfo& info);
// All of the above: everything but the checks against a loader's expectations.
void validate_dataset(const std::string& file, const DatasetInfo& info, const TransitionArrays& d);

}  // namespace csro
