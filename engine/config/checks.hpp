// The checks no single key's range can make, run once every layer is applied: train and test
// tasks fit the family, the meta-batch fits the training tasks, the checkpoint labels are ones the
// collection writes, and so on. Which envs and backends exist is not checked here: env.name is a
// schema choice (the robots of envs/robots.hpp) and the (name, backend) pair is the CLI's check
// against the env registry.
#pragma once

#include <map>
#include <string>

#include "engine/config/errors.hpp"
#include "engine/config/schema.hpp"

namespace csro::config {

// Where each key's value was last set; a key missing here holds its built-in default.
using Origins = std::map<std::string, Where>;

// Fills the derived defaults: algo.np_random_steps = -1 -> num_steps_per_eval / 2 (CSRO's t_r).
void resolve_derived(Config& config);

// Throws csro::Error (exit 2) for the first failed check, pointing where the key was set (or at
// `main_file` when it holds its built-in default).
void check_cross_keys(const Config& config, const Origins& origins, const std::string& main_file);

}  // namespace csro::config
