#include "envs/point_robot/point_robot.hpp"

#include <cmath>
#include <numbers>

namespace csro::envs {

PointRobot::PointRobot(int n_tasks) : n_tasks_(n_tasks) {
  // numpy linspace(0, pi, n): angle_k = k * (pi / (n - 1)), computed in double
  const double step = n_tasks > 1 ? std::numbers::pi / (n_tasks - 1) : 0.0;
  for (int k = 0; k < n_tasks_; ++k) {
    const double angle = k * step;
    goals_[static_cast<std::size_t>(k)] = {static_cast<float>(std::cos(angle)),
                                           static_cast<float>(std::sin(angle))};
  }
}

void PointRobot::set_task(int task) noexcept {
  task_ = task;
  position_ = Obs::Zero();
  steps_ = 0;
}

PointRobot::Obs PointRobot::reset(UniformSource) noexcept {
  position_ = Obs::Zero();
  steps_ = 0;
  return position_;
}

StepResult<PointRobot::kObsDim> PointRobot::step(const Act& action) noexcept {
  for (int i = 0; i < kActDim; ++i)
    position_[i] += denormalize_action(action[i], -kActionBound, kActionBound);
  ++steps_;
  const auto& g = goals_[static_cast<std::size_t>(task_)];
  const float dx = position_[0] - g[0], dy = position_[1] - g[1];
  StepResult<kObsDim> out;
  out.obs = position_;
  out.reward = -std::sqrt(dx * dx + dy * dy);
  out.truncated = steps_ >= kMaxSteps;
  return out;
}

}  // namespace csro::envs
