// The report's figures as gnuplot scripts and the data files they read: plain text, made here and
// rendered elsewhere (report.cpp runs gnuplot), so the text is testable without gnuplot and the
// user can re-render or restyle a figure with `gnuplot NAME.gp` in the report directory.
//
// Each script picks the pngcairo terminal when the gnuplot has it (else png), writes NAME.png,
// reads NAME.dat (blocks separated by two blank lines, addressed with `index`), and sets every
// axis range itself, so flat data gives no autoscale warnings.
#pragma once

#include <string>
#include <vector>

#include "engine/report/aggregate.hpp"

namespace csro::report {

struct Figure {
  std::string stem;     // NAME of NAME.gp, NAME.dat and NAME.png
  std::string script;   // the gnuplot commands
  std::string data;     // what NAME.dat holds
  std::string caption;  // markdown: what the figure shows
};

// A name made of [A-Za-z0-9_-] only, for file names built from env and algo names.
std::string file_safe(const std::string& name);

// Test return against training steps, one panel per protocol, one line (mean over seeds) and
// one band (+- 1 std) per algo: the seed's Figure 6.
Figure curves_figure(const std::string& env, const std::vector<const Group*>& groups);

// Offline against np_online over training, one panel per algo: the seed's Figure 7.
Figure shift_figure(const std::string& env, const std::vector<const Group*>& groups);

// For a robot with RobotInfo::context_figure (the point robot): per algo (lowest seed with
// trajectories.jsonl) the first and the middle test task of trajectories.jsonl: goal, goal
// semicircle, random and policy context, evaluation trajectory, equal axes: the seed's Figure 8.
// Returns an empty stem when no group has traces.
Figure context_figure(const std::vector<const Group*>& groups);

// The colour of a test task in the latent plot: the robot's task scalar (RobotInfo::task_scalar,
// e.g. the point robot's goal angle atan2(y, x)), the first task parameter for an env this build
// does not know, or the task index when the run has no task_params.
double task_colour(const std::string& env, int task, const std::vector<double>& params);
std::string task_colour_label(const std::string& env, bool have_params);

// PCA of each test task's z at the last evaluation, per algo (lowest seed): np_online on the
// top row, offline below, one PCA per algo fitted on both rows; colour = task_colour.
Figure latent_figure(const std::string& env, const std::vector<const Group*>& groups);

}  // namespace csro::report
