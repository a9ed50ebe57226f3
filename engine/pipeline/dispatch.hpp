// From a config's names to the compile-time types the pipeline is instantiated for: the env by
// (env.name, env.backend) from the env registry, the learner by algo.name from the learner
// registry. Unknown names are one error naming the key and the names that exist.
#pragma once

#include <string>
#include <type_traits>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/learners/registry.hpp"
#include "envs/registry.hpp"

namespace csro::pipeline {

// f(std::type_identity<E>{}) for the config's env.
template <class F>
void visit_env(const config::Config& cfg, const std::string& file, F&& f) {
  if (envs::find_env(cfg.env.name) == nullptr)
    throw Error({.file = file,
                 .key = "env.name",
                 .expected = envs::known_env_names(),
                 .found = cfg.env.name});
  if (!envs::visit(cfg.env.name, cfg.env.backend, f))
    throw Error({.file = file,
                 .key = "env.backend",
                 .expected = "one of " + envs::known_backends(cfg.env.name) + " for " +
                             cfg.env.name + (CSRO_HAVE_MUJOCO ? "" : " (this build has no MuJoCo)"),
                 .found = "\"" + cfg.env.backend + "\""});
}

// f(std::type_identity<R>{}) for the config's learner registration.
template <class F>
void visit_learner(const config::Config& cfg, const std::string& file, F&& f) {
  if (!learners::visit(cfg.algo.name, f))
    throw Error({.file = file,
                 .key = "algo.name",
                 .expected = "one of " + learners::known_names(),
                 .found = "\"" + cfg.algo.name + "\""});
}

// f.template operator()<E, R>() for the config's env and learner.
template <class F>
void visit_run(const config::Config& cfg, const std::string& file, F&& f) {
  visit_env(cfg, file, [&]<class E>(std::type_identity<E>) {
    visit_learner(cfg, file,
                  [&]<class R>(std::type_identity<R>) { f.template operator()<E, R>(); });
  });
}

}  // namespace csro::pipeline
