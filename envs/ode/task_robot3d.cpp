#include "envs/ode/task_robot3d.hpp"

#include "envs/ode/ode_init.hpp"

namespace csro::envs::ode {

void TaskRobot3d::reset(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  ensure_ode_ready();
  set_state(qpos, qvel);
  ctrl_.fill(0.0f);
}

void TaskRobot3d::step(std::span<const float> ctrl) noexcept {
  ensure_ode_ready();
  for (std::size_t i = 0; i < ctrl.size(); ++i) ctrl_[i] = ctrl[i];
  Robot3d::step(ctrl);
}

std::array<double, 3> TaskRobot3d::torso_origin() const noexcept {
  const Vec3 p = root_origin();
  return {p.x, p.y, p.z};
}

std::array<double, 2> TaskRobot3d::mass_center_xy() const noexcept {
  double c[3];
  mass_center(c);
  return {c[0], c[1]};
}

void TaskRobot3d::com_blocks(std::span<double> cinert, std::span<double> cvel) const noexcept {
  double croot[3];
  mass_center(croot);
  for (int b = 0; b < mj_body_count(); ++b) {
    double com[3], inertia[6], omega[3], vcom[3];
    mj_body_kinematics(b, com, inertia, omega, vcom);
    const double m = mj_mass(b);
    const double d[3] = {com[0] - croot[0], com[1] - croot[1], com[2] - croot[2]};
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    // parallel axes: I_c = I_com + m (|d|^2 E - d d^T)
    const double ci[10] = {inertia[0] + m * (dd - d[0] * d[0]),
                           inertia[1] + m * (dd - d[1] * d[1]),
                           inertia[2] + m * (dd - d[2] * d[2]),
                           inertia[3] - m * d[0] * d[1],
                           inertia[4] - m * d[0] * d[2],
                           inertia[5] - m * d[1] * d[2],
                           m * d[0],
                           m * d[1],
                           m * d[2],
                           m};
    const auto row = static_cast<std::size_t>(b + 1);
    for (std::size_t k = 0; k < 10; ++k) cinert[10 * row + k] = ci[k];
    // the body-fixed point at c_root moves with v_com + omega x (c_root - com)
    const double r[3] = {-d[0], -d[1], -d[2]};
    const double vc[3] = {vcom[0] + omega[1] * r[2] - omega[2] * r[1],
                          vcom[1] + omega[2] * r[0] - omega[0] * r[2],
                          vcom[2] + omega[0] * r[1] - omega[1] * r[0]};
    for (std::size_t k = 0; k < 3; ++k) {
      cvel[6 * row + k] = omega[k];
      cvel[6 * row + 3 + k] = vc[k];
    }
  }
}

void TaskRobot3d::actuator_forces(std::span<double> qfrc) const noexcept {
  for (std::size_t i = 0; i < 6; ++i) qfrc[i] = 0.0;
  const RobotSpec3d& s = spec();
  for (std::size_t j = 0; j < s.hinges.size(); ++j)
    qfrc[6 + j] = s.hinges[j].gear * ctrl_[static_cast<std::size_t>(s.hinges[j].actuator)];
}

void TaskRobot3d::external_forces(std::span<double> out) const noexcept {
  for (double& f : out) f = 0.0;
}

}  // namespace csro::envs::ode
