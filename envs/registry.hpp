// The environments by config (name, backend). Learners are templates over an env type, so "by
// name" means a compile-time list of types plus a lookup that hands the caller the matching type:
//
//   envs::visit(cfg.env.name, cfg.env.backend, [&]<class E>(std::type_identity<E>) { run<E>(cfg);
//   });
//
// One robot keeps its name on every backend (cheetah_vel on box2d, ode and mujoco), so a config
// switches simulator by env.backend alone. What its backends share (the learner's shape, how the
// report shows it) is its robot in envs/robots.hpp, the list engine/ reads.
//
// Adding a robot: its shared task header (e.g. envs/planar/half_cheetah_vel.hpp) defines a Spec
// struct (kName, kLatent, kNextObsInContext, kTaskScalar, kContextFigure) and the env class
// template over a backend's robot that derives from it; add the Spec to RobotList in
// envs/robots.hpp. Then, for each backend it runs on, a header naming the type (e.g.
// envs/box2d/half_cheetah_vel.hpp) and one line in that backend's envs.hpp; and a
// configs/<name>.toml. Checked at compile time: (name, backend) pairs are unique, every backend
// of one name agrees on the sizes, every env's name is a robot with the env's learner shape, and
// every robot has an env.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <type_traits>

#include "envs/box2d/envs.hpp"
#include "envs/ode/envs.hpp"
#include "envs/point_robot/point_robot.hpp"
#include "envs/robots.hpp"
#if CSRO_HAVE_MUJOCO
#include "envs/mujoco/envs.hpp"
#endif

namespace csro::envs {

#if CSRO_HAVE_MUJOCO
using MujocoEnvs = mujoco::Envs;
#else
using MujocoEnvs = TypeList<>;  // built without MuJoCo (CSRO_WITH_MUJOCO off or not found)
#endif

namespace detail {
template <class... L>
struct Concat;
template <class... A>
struct Concat<TypeList<A...>> {
  using type = TypeList<A...>;
};
template <class... A, class... B, class... Rest>
struct Concat<TypeList<A...>, TypeList<B...>, Rest...> {
  using type = typename Concat<TypeList<A..., B...>, Rest...>::type;
};
}  // namespace detail

using EnvList = detail::Concat<TypeList<PointRobot>, box2d::Envs, ode::Envs, MujocoEnvs>::type;

struct EnvInfo {
  std::string_view name, backend;
  int obs_dim, act_dim, max_steps, task_param_dim;
  int latent;  // the learner's shape, as its robot states it (RobotInfo)
  bool next_obs_in_context;
};

namespace detail {
template <class... E>
constexpr auto infos(TypeList<E...>) {
  return std::array<EnvInfo, sizeof...(E)>{EnvInfo{E::kName, E::kBackend, E::kObsDim, E::kActDim,
                                                   E::kMaxSteps, E::kTaskParamDim, E::kLatent,
                                                   E::kNextObsInContext}...};
}
template <std::size_t N>
constexpr bool unique_and_same_sizes(const std::array<EnvInfo, N>& all) {
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = i + 1; j < N; ++j) {
      const EnvInfo &a = all[i], &b = all[j];
      if (a.name != b.name) continue;
      if (a.backend == b.backend) return false;
      if (a.obs_dim != b.obs_dim || a.act_dim != b.act_dim || a.max_steps != b.max_steps ||
          a.task_param_dim != b.task_param_dim)
        return false;
    }
  return true;
}
template <std::size_t N>
constexpr bool match_robots(const std::array<EnvInfo, N>& all) {
  // by value, not through find_robot's pointer: GCC's UBSan builds cannot fold a pointer's
  // comparison with nullptr in a constant expression
  for (const EnvInfo& e : all) {
    bool matched = false;
    for (const RobotInfo& robot : kRobotInfos)
      matched = matched || (robot.name == e.name && robot.latent == e.latent &&
                            robot.next_obs_in_context == e.next_obs_in_context);
    if (!matched) return false;
  }
  for (const RobotInfo& robot : kRobotInfos) {
    bool built = false;
    for (const EnvInfo& e : all) built = built || e.name == robot.name;
    if (!built) return false;
  }
  return true;
}
}  // namespace detail

inline constexpr auto kEnvInfos = detail::infos(EnvList{});
static_assert(detail::unique_and_same_sizes(kEnvInfos),
              "an env is registered twice on one backend, or its backends disagree on sizes");
static_assert(detail::match_robots(kEnvInfos),
              "an env's name is not in RobotList (envs/robots.hpp) or its learner shape differs "
              "from its robot's, or a robot has no env");

// nullptr when there is no such (name, backend).
constexpr const EnvInfo* find_env(std::string_view name, std::string_view backend) {
  for (const auto& info : kEnvInfos)
    if (info.name == name && info.backend == backend) return &info;
  return nullptr;
}

// The env's first registration on any backend; nullptr when the name is unknown.
constexpr const EnvInfo* find_env(std::string_view name) {
  for (const auto& info : kEnvInfos)
    if (info.name == name) return &info;
  return nullptr;
}

// "\"box2d\", \"ode\"": the backends `name` is built for, for error messages.
inline std::string known_backends(std::string_view name) {
  std::string out;
  for (const auto& info : kEnvInfos)
    if (info.name == name) {
      if (!out.empty()) out += ", ";
      out += '"';
      out += info.backend;
      out += '"';
    }
  return out;
}

// Calls f(std::type_identity<E>{}) for the env (name, backend); returns false if there is none.
template <class F>
bool visit(std::string_view name, std::string_view backend, F&& f) {
  return [&]<class... E>(TypeList<E...>) {
    return (
        (E::kName == name && E::kBackend == backend ? (f(std::type_identity<E>{}), true) : false) ||
        ...);
  }(EnvList{});
}

}  // namespace csro::envs
