// Point-Robot (CSRO rlkit/envs/point_robot.py; environments.md section 2.1): a point in the plane
// starting at (0, 0) moves by Delta = clip(0.1 a, -0.1, 0.1) per step and is rewarded with the
// negative distance to its goal after the move. The 40 goals lie on the upper unit semicircle at
// angles k pi / 39 (numpy linspace(0, pi, 40)). Episodes end by the time limit only (20 steps).
// No physics engine.
#pragma once

#include <array>
#include <cmath>
#include <span>

#include "envs/env.hpp"

namespace csro::envs {

class PointRobot {
 public:
  static constexpr std::string_view kName = "point_robot";
  static constexpr std::string_view kBackend = "none";
  static constexpr int kObsDim = 2;
  static constexpr int kActDim = 2;
  static constexpr int kMaxSteps = 20;
  static constexpr int kTaskParamDim = 2;  // the goal (x, y)
  // the point robot is its own robot description (envs/robots.hpp): no other backend shares it
  static constexpr int kLatent = 20;
  static constexpr bool kNextObsInContext = false;
  static constexpr TaskScalar kTaskScalar{
      "goal angle atan2(y, x) [rad]", 2,
      [](std::span<const double> g) { return std::atan2(g[1], g[0]); }};
  static constexpr bool kContextFigure = true;
  static constexpr int kMaxTasks = 1024;
  static constexpr float kActionBound = 0.1f;  // the raw action box is [-0.1, 0.1]^2
  using Obs = VecF<kObsDim>;
  using Act = VecF<kActDim>;

  // n_tasks goals on the semicircle; 1 <= n_tasks <= kMaxTasks (the caller validates the config).
  explicit PointRobot(int n_tasks = 40);
  // The goals are always the even grid: the reference's point robot has no random family.
  explicit PointRobot(const TaskFamily& family) : PointRobot(family.n_tasks) {}

  int task_count() const noexcept { return n_tasks_; }
  int task() const noexcept { return task_; }
  std::span<const float> task_params(int task) const noexcept {
    return {goals_[static_cast<std::size_t>(task)].data(), kTaskParamDim};
  }
  void set_task(int task) noexcept;
  // The start is (0, 0) without noise; `noise` is not drawn from.
  Obs reset(UniformSource noise) noexcept;
  StepResult<kObsDim> step(const Act& action) noexcept;
  int steps() const noexcept { return steps_; }
  const Obs& position() const noexcept { return position_; }

 private:
  int n_tasks_;
  int task_ = 0;
  int steps_ = 0;
  Obs position_ = Obs::Zero();
  std::array<std::array<float, 2>, kMaxTasks> goals_{};
};

static_assert(Env<PointRobot>);

}  // namespace csro::envs
