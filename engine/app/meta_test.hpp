// `csro compare --meta-run DIR` (compare.hpp, (c)): a finished `csro run` meta-tested on several
// physics backends of its robot. Its own translation unit: it instantiates the learner of every
// robot and learner, as pipeline/commands.cpp does.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "engine/compare/compare.hpp"

namespace csro::app {

// run_dir: a finished run (config.toml, checkpoints/latest.ckpt with every iteration, and the
// datasets its config names); its config.toml, not the compared config, says what was trained.
// env: the compared robot (the run must be of it); backends: those compared, which must include
// the run's own; threads: for the evaluation only (results do not depend on it).
compare::Transfer meta_test_on_backends(const std::filesystem::path& run_dir,
                                        const std::string& env,
                                        const std::vector<std::string>& backends, int threads);

}  // namespace csro::app
