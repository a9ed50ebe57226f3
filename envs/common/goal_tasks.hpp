// The task tables of Ant-Goal and Humanoid-Dir (environments.md 2.3, 2.4), shared by every
// backend so one config gives the same tasks on ODE and MuJoCo.
//   ant:      g_k = 2 (cos phi_k, sin phi_k), phi_k = 2 pi k / n (numpy linspace(0, 2pi,
//   n+1)[:-1]);
//             randomize: phi ~ U(0, 2pi) from numpy's generator seeded with the family's seed
//             (CSRO seeds 1334: set env.task_seed = 1334 for its set), radius 2.
//   humanoid: theta_k = 2 pi k / n; randomize: theta ~ U(0, 2pi) (the reference is unseeded;
//             here the family's seed makes it reproducible).
#pragma once

#include <vector>

#include "envs/env.hpp"

namespace csro::envs {

// n_tasks x 2 goal coordinates (x0, y0, x1, y1, ...), metres.
std::vector<float> ant_goals(const TaskFamily& family);
// n_tasks directions, radians.
std::vector<float> humanoid_directions(const TaskFamily& family);

}  // namespace csro::envs
