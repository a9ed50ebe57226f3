// The learner sizes compiled for each environment (spec 6.1): latent, context layout and the
// largest meta-batch T, context N and RL batch B a config may ask for. Shared by `csro run` and
// `csro compare --meta-run`, which must build the trainer a run trained. Keyed by the env's name,
// so every backend of one robot shares one learner instantiation.
#pragma once

#include <string_view>

#include "engine/csro/trainer.hpp"

namespace csro::app {

struct LearnerShape {
  int latent;
  bool next_obs_in_context;
};
constexpr LearnerShape learner_shape(std::string_view env) {
  if (env == "hopper_rand_params") return {20, true};
  if (env == "walker_rand_params") return {40, true};
  return {20, false};  // point_robot, cheetah_vel, ant_goal, humanoid_dir
}
template <class E>
struct LearnerDims {
  static constexpr LearnerShape kShape = learner_shape(E::kName);
  using type =
      meta::Dims<E::kObsDim, E::kActDim, kShape.latent, kShape.next_obs_in_context, 16, 1024, 256>;
};

}  // namespace csro::app
