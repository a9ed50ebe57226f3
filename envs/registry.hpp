// The environments by config (name, backend). Learners are templates over an env type, so "by
// name" means a compile-time list of types plus a lookup that hands the caller the matching type:
//
//   envs::visit(cfg.env.name, cfg.env.backend, [&]<class E>(std::type_identity<E>) { run<E>(cfg);
//   });
//
// One robot keeps its name on every backend (cheetah_vel on box2d, ode and mujoco), so a config
// switches simulator by env.backend alone. Adding an environment = one line in its backend's
// envs.hpp. (name, backend) pairs must be unique, and every backend of one name must agree on
// the sizes (both checked at compile time).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <type_traits>

#include "envs/box2d/envs.hpp"
#include "envs/ode/envs.hpp"
#include "envs/point_robot/point_robot.hpp"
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
};

namespace detail {
template <class... E>
constexpr auto infos(TypeList<E...>) {
  return std::array<EnvInfo, sizeof...(E)>{
      EnvInfo{E::kName, E::kBackend, E::kObsDim, E::kActDim, E::kMaxSteps, E::kTaskParamDim}...};
}
template <std::size_t N>
constexpr bool consistent(const std::array<EnvInfo, N>& all) {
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
}  // namespace detail

inline constexpr auto kEnvInfos = detail::infos(EnvList{});
static_assert(detail::consistent(kEnvInfos),
              "an env is registered twice on one backend, or its backends disagree on sizes");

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

// "point_robot, cheetah_vel, ..." (each name once) for error messages.
inline std::string known_env_names() {
  std::string out;
  for (std::size_t i = 0; i < kEnvInfos.size(); ++i) {
    if (find_env(kEnvInfos[i].name) != &kEnvInfos[i]) continue;
    if (!out.empty()) out += ", ";
    out += kEnvInfos[i].name;
  }
  return out;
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
