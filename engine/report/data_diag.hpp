// The data a run trained on, as the report's "Data" section shows it (issue 15, item 2): the
// behaviour agents' return per checkpoint label, from the collection's collect.csv, with the
// labels the config keeps marked; and, for a robot whose observations and goals are points in the
// plane (RobotInfo::context_figure: the point robot), how aligned the dataset's actions are with
// the goal at each label: the cosine between the action a and goal - s.
//
// A run's collection is its config.toml's data.dir, relative to the directory the run was made
// in (which the report does not know): it is looked for as written (from the current
// directory), then relative to the run directory's parent, then as <run parent>/<last part of
// data.dir> (a sweep's <root>/collect beside its runs); with data.dir = "" it is the run
// directory itself. A collection that is not found is reported as such, with the places tried.
//
// load_collections reads files; the summaries (label_returns, label_alignment) and the figure
// are pure.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "engine/data/dataset_info.hpp"
#include "engine/report/aggregate.hpp"
#include "engine/report/plots.hpp"
#include "engine/report/run_data.hpp"

namespace csro::report {

// One row of collect.csv: task,label,step,det_return,sample_return_mean (NaN where not measured).
struct BehaviourReturn {
  int task = 0;
  std::int64_t label = 0;
  std::int64_t step = 0;
  double det_return = 0, sample_return = 0;
};
// collect.csv; bad input is a csro::Error naming the file, the line and the column.
std::vector<BehaviourReturn> parse_collect_csv(std::string_view text, const std::string& file);

// One task's actions against its goal at one behaviour label.
struct TaskAlignment {
  int task = 0;
  std::int64_t label = 0;
  double cos_all = 0;   // mean over the label's transitions of cos(a, goal - s)
  double cos_near = 0;  // the same over those with |s| < near_radius (NaN when there is none)
  std::int64_t n_all = 0, n_near = 0;
};
inline constexpr double kNearRadius = 0.3;
// Per label (increasing) of one task's transitions: observations and goal are the first two
// numbers of s and of the task parameters; a transition with a = 0 or s = goal is left out.
std::vector<TaskAlignment> goal_alignment(int task, const TransitionArrays& data, int obs_dim,
                                          int act_dim, std::span<const float> goal,
                                          double near_radius = kNearRadius);

struct Collection {
  std::string env;
  std::string data_dir;       // data.dir as the config says ("": the run directory)
  std::filesystem::path dir;  // where it was found, or data.dir (the run directory for "")
  bool found = false;         // collect.csv was there
  std::vector<std::filesystem::path> tried;             // the places looked at, when not found
  std::vector<std::filesystem::path> runs;              // the run directories that use it
  std::vector<std::int64_t> train_labels, eval_labels;  // the labels the config keeps
  std::vector<BehaviourReturn> returns;                 // collect.csv
  bool planar = false;  // the robot's observations and goals are points in the plane
  std::vector<TaskAlignment> alignment;  // planar: every task's datasets/task_NN.h5
  std::string alignment_note;            // planar without alignment: why
};

// The collections of `runs` (runs with no config.toml are left out), one per directory, in the
// order of the runs. Reads collect.csv and, for a planar robot, every dataset of the collection.
// A collection that is not there is returned with found = false; a malformed one throws.
std::vector<Collection> load_collections(const std::vector<Run>& runs);

// The labels data.train_epoch / eval_epoch keep: [start, stop) by step.
std::vector<std::int64_t> kept_labels(std::span<const std::int64_t> range);

// Over tasks, per label (increasing): mean ± std of the finite values.
struct LabelReturn {
  std::int64_t label = 0;
  MeanStd det, sample;
};
std::vector<LabelReturn> label_returns(const std::vector<BehaviourReturn>& rows);
struct LabelAlignment {
  std::int64_t label = 0;
  MeanStd all, near;                   // over tasks of each task's mean cosine
  std::int64_t n_all = 0, n_near = 0;  // transitions, summed over tasks
};
std::vector<LabelAlignment> label_alignment(const std::vector<TaskAlignment>& rows);

// The behaviour return per label (and, for a planar robot, the alignment) of one collection;
// `stem` names its files.
Figure data_figure(const Collection& c, const std::string& stem);

}  // namespace csro::report
