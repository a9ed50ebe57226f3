// The robots by config name, each once whatever backends it runs on, with what all its backends
// share: the learner's shape (spec 6.1) and how the report shows its tasks. No physics engine is
// included here, so engine/ reads this list (the config checks env.name against it, the report
// colours tasks by it); registry.hpp lists the envs (robot x backend) and checks each against
// its robot here.
//
// A robot is a type with the static members RobotInfo reads: the point robot itself, or the Spec
// struct in a robot's shared task header that every backend's env class derives from.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "envs/common/ant_goal.hpp"
#include "envs/common/humanoid_dir.hpp"
#include "envs/env.hpp"
#include "envs/planar/half_cheetah_vel.hpp"
#include "envs/planar/rand_params_env.hpp"
#include "envs/point_robot/point_robot.hpp"

namespace csro::envs {

// In the order error messages list them.
using RobotList =
    TypeList<PointRobot, CheetahVelSpec, AntGoalSpec, HumanoidDirSpec, HopperSpec, WalkerSpec>;

struct RobotInfo {
  std::string_view name;     // kName: env.name in a config
  int latent;                // kLatent: L, the width of the task representation z
  bool next_obs_in_context;  // kNextObsInContext: context rows are [s, a, r, s'], not [s, a, r]
  TaskScalar task_scalar;    // kTaskScalar: what the report's latent plot colours a task by
  bool context_figure;       // kContextFigure: obs and goals are points in the plane, so the
                             // report draws the context figure (the seed's Figure 8)
};

namespace detail {
template <class... R>
constexpr auto robot_infos(TypeList<R...>) {
  return std::array<RobotInfo, sizeof...(R)>{
      RobotInfo{R::kName, R::kLatent, R::kNextObsInContext, R::kTaskScalar, R::kContextFigure}...};
}
template <std::size_t N>
constexpr bool unique_names(const std::array<RobotInfo, N>& all) {
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = i + 1; j < N; ++j)
      if (all[i].name == all[j].name) return false;
  return true;
}
}  // namespace detail

inline constexpr auto kRobotInfos = detail::robot_infos(RobotList{});
static_assert(detail::unique_names(kRobotInfos), "two robots share one name");

// nullptr when no robot has this name.
constexpr const RobotInfo* find_robot(std::string_view name) {
  for (const auto& info : kRobotInfos)
    if (info.name == name) return &info;
  return nullptr;
}

// "point_robot, cheetah_vel, ..." for error messages.
inline std::string known_env_names() {
  std::string out;
  for (const auto& info : kRobotInfos) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

}  // namespace csro::envs
