// The environments by config name. Learners are templates over an env type, so "by name" means
// a compile-time list of types plus a lookup that hands the caller the matching type:
//
//   envs::visit(config.env.name, [&]<class E>(std::type_identity<E>) { run<E>(config); });
//
// Adding an environment = one line in EnvList. Names must be unique (checked at compile time).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <type_traits>

#include "envs/box2d/half_cheetah_vel.hpp"
#include "envs/box2d/hopper_rand_params.hpp"
#include "envs/box2d/walker_rand_params.hpp"
#include "envs/point_robot/point_robot.hpp"

namespace csro::envs {

template <class... E>
struct TypeList {};
using EnvList = TypeList<PointRobot, box2d::HalfCheetahVel, box2d::HopperRandParams, box2d::WalkerRandParams>;

struct EnvInfo {
  std::string_view name;
  int obs_dim, act_dim, max_steps, task_param_dim;
};

namespace detail {
template <class... E>
constexpr bool unique_names(TypeList<E...>) {
  constexpr std::string_view names[] = {E::kName...};
  for (std::size_t i = 0; i < sizeof...(E); ++i)
    for (std::size_t j = i + 1; j < sizeof...(E); ++j)
      if (names[i] == names[j]) return false;
  return true;
}
template <class... E>
constexpr auto infos(TypeList<E...>) {
  return std::array<EnvInfo, sizeof...(E)>{
      EnvInfo{E::kName, E::kObsDim, E::kActDim, E::kMaxSteps, E::kTaskParamDim}...};
}
}  // namespace detail

static_assert(detail::unique_names(EnvList{}), "two environments share a config name");
inline constexpr auto kEnvInfos = detail::infos(EnvList{});

// nullptr when the name is unknown.
constexpr const EnvInfo* find_env(std::string_view name) {
  for (const auto& info : kEnvInfos)
    if (info.name == name) return &info;
  return nullptr;
}

// "point_robot, ..." for error messages.
inline std::string known_env_names() {
  std::string out;
  for (const auto& info : kEnvInfos) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

// Calls f(std::type_identity<E>{}) for the env named `name`; returns false if there is none.
template <class F>
bool visit(std::string_view name, F&& f) {
  return [&]<class... E>(TypeList<E...>) {
    return ((E::kName == name ? (f(std::type_identity<E>{}), true) : false) || ...);
  }(EnvList{});
}

}  // namespace csro::envs
