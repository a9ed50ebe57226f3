// The learner sizes compiled for each environment (spec 6.1): the latent and context layout its
// robot states (E::kLatent, E::kNextObsInContext, from the robot's Spec in envs/robots.hpp) and
// the largest meta-batch T, context N and RL batch B a config may ask for. Shared by `csro run`
// and `csro compare --meta-run`, which must build the trainer a run trained. Every backend of one
// robot has the same sizes, so they share one learner instantiation.
#pragma once

#include "engine/csro/trainer.hpp"

namespace csro::app {

template <class E>
struct LearnerDims {
  using type = meta::Dims<E::kObsDim, E::kActDim, E::kLatent, E::kNextObsInContext, 16, 1024, 256>;
};

}  // namespace csro::app
