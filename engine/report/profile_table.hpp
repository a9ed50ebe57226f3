// The report's profile section: per group, the profiling counters of its runs (profile.json,
// engine/core/profile.hpp) as a table, the mean over the seeds that have them of each counter's
// share of the run's wall time and its µs per call, and one figure per env, a gnuplot bar chart
// of the shares (one bar per group). Runs without counters (no profile.json: made before them;
// or made with CSRO_PROFILE=0) are listed as such.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/report/aggregate.hpp"
#include "engine/report/plots.hpp"

namespace csro::report {

struct ProfileSection {
  std::string markdown;          // "### Profile" and what follows
  std::optional<Figure> figure;  // none when no run of the env has counters
};

ProfileSection profile_section(const std::string& env, const std::vector<const Group*>& groups);

}  // namespace csro::report
