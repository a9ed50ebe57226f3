#include "envs/env.hpp"

namespace csro::envs {

bool interpolated_split(int n_tasks, int n_train, int n_eval, std::span<int> train_out,
                        std::span<int> eval_out) {
  if (n_eval <= 0 || n_train <= 0 || n_train + n_eval != n_tasks) return false;
  if (static_cast<int>(train_out.size()) != n_train || static_cast<int>(eval_out.size()) != n_eval)
    return false;
  const int gap = n_train / n_eval + 1;
  for (int k = 0; k < n_eval; ++k) {
    eval_out[k] = k * gap + 2;
    if (eval_out[k] >= n_tasks) return false;
  }
  int t = 0, e = 0;
  for (int i = 0; i < n_tasks; ++i) {
    if (e < n_eval && eval_out[e] == i) {
      ++e;
      continue;
    }
    train_out[t++] = i;
  }
  return t == n_train;
}

}  // namespace csro::envs
