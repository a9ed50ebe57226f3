#include "envs/mujoco/robots.hpp"

#include <stdexcept>
#include <string>

namespace csro::envs::mujoco {
namespace {

constexpr int kTorso = 1;  // body index

Robot model_of(const ModelSpec& model) {
  if (&model == &kCheetah) return Robot::kHalfCheetah;
  if (&model == &kHopper) return Robot::kHopper;
  if (&model == &kWalker) return Robot::kWalker2d;
  throw std::logic_error("mujoco: no MJCF model for this planar model spec");
}

void copy(const mjtNum* src, std::span<double> out) noexcept {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = src[i];
}

}  // namespace

SimRobot::SimRobot(Robot robot, int nq, int nv, int nu, int frame_skip)
    : sim_(model_xml(robot), model_name(robot)), frame_skip_(frame_skip) {
  if (sim_.nq() != nq || sim_.nv() != nv || sim_.model()->nu != nu)
    throw std::logic_error(std::string(model_name(robot)) +
                           ": the MuJoCo model does not have the expected dofs");
}

void SimRobot::get_state(std::span<double> qpos, std::span<double> qvel) const noexcept {
  copy(sim_.data()->qpos, qpos.first(static_cast<std::size_t>(sim_.nq())));
  copy(sim_.data()->qvel, qvel.first(static_cast<std::size_t>(sim_.nv())));
}

void SimRobot::step(std::span<const float> ctrl) noexcept {
  mjData* d = sim_.data();
  for (std::size_t i = 0; i < ctrl.size(); ++i) d->ctrl[i] = ctrl[i];
  sim_.step(frame_skip_);
}

PlanarRobot::PlanarRobot(const ModelSpec& model, const Options&)
    : SimRobot(model_of(model), model.dof_count(), model.dof_count(), model.joint_count(),
               model.frame_skip),
      model_(&model) {
  // set_scale's layout: one geom per body plus the floor (geom 0), in the planar body order
  const mjModel* m = sim_.model();
  if (&model != &kCheetah && (m->nbody != model.body_count + 1 || m->ngeom != model.body_count + 1))
    throw std::logic_error(std::string(model_name(model_of(model))) +
                           ": the MuJoCo model does not match the planar model spec");
}

// spec 2.7 / 6: body b > 0 is planar body b - 1, geom 0 the floor, geom g > 0 the capsule of
// planar body g - 1, dof 3 + j the hinge j.
void PlanarRobot::set_scale(const PhysicsScale& s) noexcept {
  mjModel* m = sim_.model();
  const mjModel* m0 = sim_.nominal();
  for (int b = 1; b < m->nbody; ++b) {
    const auto k = static_cast<std::size_t>(b - 1);
    m->body_mass[b] = m0->body_mass[b] * s.mass[k];
    m->body_inertia[3 * b + 1] = m0->body_inertia[3 * b + 1] * s.inertia[k];
  }
  for (int j = 0; j < model_->joint_count(); ++j)
    m->dof_damping[3 + j] = m0->dof_damping[3 + j] * s.damping[static_cast<std::size_t>(j)];
  for (int g = 0; g < m->ngeom; ++g)
    m->geom_friction[3 * g] = m0->geom_friction[3 * g] * s.friction[static_cast<std::size_t>(g)];
}

std::array<float, 3> PlanarRobot::torso_xpos() const noexcept {
  const mjtNum* p = sim_.data()->xpos + 3 * kTorso;
  return {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
}

AntRobot::AntRobot(const Options&) : SimRobot(Robot::kAnt, 15, 14, 8, 5) {
  if (sim_.model()->nbody != 14)
    throw std::logic_error("ant: the MuJoCo model does not have 14 bodies");
}

std::array<double, 3> AntRobot::torso_origin() const noexcept {
  const mjtNum* p = sim_.data()->xpos + 3 * kTorso;
  return {p[0], p[1], p[2]};
}

void AntRobot::external_forces(std::span<double> out) const noexcept {
  copy(sim_.data()->cfrc_ext, out);
}

HumanoidRobot::HumanoidRobot(const Options&) : SimRobot(Robot::kHumanoid, 24, 23, 17, 5) {
  if (sim_.model()->nbody != 14)
    throw std::logic_error("humanoid: the MuJoCo model does not have 14 bodies");
}

std::array<double, 2> HumanoidRobot::mass_center_xy() const noexcept {
  const mjModel* m = sim_.model();
  const mjData* d = sim_.data();
  double total = 0.0, x = 0.0, y = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    total += m->body_mass[b];
    x += m->body_mass[b] * d->xipos[3 * b];
    y += m->body_mass[b] * d->xipos[3 * b + 1];
  }
  return {x / total, y / total};
}

void HumanoidRobot::com_blocks(std::span<double> cinert, std::span<double> cvel) const noexcept {
  copy(sim_.data()->cinert, cinert);
  copy(sim_.data()->cvel, cvel);
}

void HumanoidRobot::actuator_forces(std::span<double> qfrc) const noexcept {
  copy(sim_.data()->qfrc_actuator, qfrc);
}

void HumanoidRobot::external_forces(std::span<double> out) const noexcept {
  copy(sim_.data()->cfrc_ext, out);
}

}  // namespace csro::envs::mujoco
