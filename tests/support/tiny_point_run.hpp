// The --set list of the smallest whole point-robot run the integration tests make from
// configs/point_robot.toml: a few hundred steps of everything (a couple of seconds), shared by
// the point-robot run, sweep-grid and profile integration tests.
#pragma once

#include <string>
#include <vector>

namespace csro::test {

// 12 tasks (9 train, test tasks 2 6 10), SAC agents of 300 steps, 3 meta-training iterations of
// 4 steps.
inline const std::vector<std::string> kTinyPointRobot = {"env.n_tasks=12",
                                                         "env.n_train_tasks=9",
                                                         "env.n_eval_tasks=3",
                                                         "collect.hidden_size=256",
                                                         "collect.batch_size=32",
                                                         "collect.total_steps=300",
                                                         "collect.seed_steps=100",
                                                         "collect.eval_every=100",
                                                         "collect.det_eval_episodes=1",
                                                         "collect.sample_eval_episodes=2",
                                                         "data.train_epoch=[100, 300, 100]",
                                                         "data.eval_epoch=[100, 300, 100]",
                                                         "data.n_trj=2",
                                                         "algo.meta_batch=4",
                                                         "algo.embedding_batch_size=32",
                                                         "algo.batch_size=16",
                                                         "algo.num_iterations=3",
                                                         "algo.num_train_steps_per_itr=4",
                                                         "algo.num_steps_per_eval=40",
                                                         "algo.num_evals=1",
                                                         "util.checkpoint_every=1"};

}  // namespace csro::test
