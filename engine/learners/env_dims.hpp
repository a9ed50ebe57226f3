// The learner sizes compiled for each environment (spec 6.1): the env's latent size and context
// layout (declared beside its name: envs/registry.hpp), and the largest meta-batch T = 16,
// context N = 1024 and RL batch B = 256 a config may ask for. Every backend of one robot shares
// one learner instantiation.
#pragma once

#include "engine/learners/learner.hpp"

namespace csro::learners {

template <class E>
struct DimsOf {
  using type = Dims<E::kObsDim, E::kActDim, E::kLatent, E::kNextObsInContext, 16, 1024, 256>;
};

}  // namespace csro::learners
