#include "envs/mujoco/models.hpp"

#include <stdexcept>

namespace csro::envs::mujoco {
namespace {

// The models are envs/mujoco/models/*.xml, embedded at build time (embed_models.cmake). What each
// file takes from the spec:
// half_cheetah.xml, spec 3.1: Euler 0.01, settotalmass 14, springs toward 0, robot-floor contacts
//   only (robot conaffinity 0), mu 0.4 everywhere. Capsules by pos + axisangle about y +
//   half-length.
// hopper.xml, spec 3.2: RK4 0.004, armature 1, damping 1, geoms condim 1 (frictionless body-body
//   contacts), margin 0.001, floor condim 3 with the default friction 1; every non-adjacent pair
//   collides. rootz carries ref 1.25, so qpos[1] is the absolute torso height.
// walker2d.xml, spec 3.3: RK4 0.004, armature 0.01, damping 0.1, robot conaffinity 0 (floor
//   contacts only), default friction 0.7 (the floor), robot geoms 0.9, the left foot 1.9; both
//   legs in the plane.
// ant.xml, spec 3.4: RK4 0.01, density 5, margin 0.01, armature 1, damping 1, robot-floor contacts
//   only. Legs 1..4 = (+,+), (-,+), (-,-), (+,-); the actuators list hip_4, ankle_4 first.
// humanoid.xml, spec 3.5: RK4 0.003, PGS 50 iterations, armature/damping per joint, condim 1
//   robot geoms with self-collision (non-adjacent bodies), margin 0.001, floor condim 3 friction
//   (1, 0.1, 0.1). lwaist and pelvis carry the tiny pitch quat (1, 0, -0.002, 0). Multi-joint
//   bodies compose in the listed order. The two hipknee tendons of gym's file have no stiffness
//   or limits: left out.
#include "envs/mujoco/model_text.inc"

}  // namespace

std::string_view model_xml(Robot robot) noexcept {
  switch (robot) {
    case Robot::kHalfCheetah:
      return kHalfCheetah;
    case Robot::kHopper:
      return kHopper;
    case Robot::kWalker2d:
      return kWalker2d;
    case Robot::kAnt:
      return kAnt;
    case Robot::kHumanoid:
      return kHumanoid;
  }
  return {};
}

std::string_view model_name(Robot robot) noexcept {
  switch (robot) {
    case Robot::kHalfCheetah:
      return "half_cheetah";
    case Robot::kHopper:
      return "hopper";
    case Robot::kWalker2d:
      return "walker2d";
    case Robot::kAnt:
      return "ant";
    case Robot::kHumanoid:
      return "humanoid";
  }
  return {};
}

std::string welded_xml(std::string_view xml) {
  std::string out;
  out.reserve(xml.size() + 64);
  bool option_done = false;
  std::size_t pos = 0;
  while (pos < xml.size()) {
    std::size_t end = xml.find('\n', pos);
    end = end == std::string_view::npos ? xml.size() : end + 1;
    std::string_view line = xml.substr(pos, end - pos);
    pos = end;
    if (line.find("<joint name=\"root") != std::string_view::npos) continue;
    const std::size_t opt = line.find("<option ");
    if (!option_done && opt != std::string_view::npos) {
      const std::size_t close = line.find("/>", opt);
      if (close == std::string_view::npos)
        throw std::logic_error("welded_xml: <option .../> must be on one line");
      out.append(line.substr(0, close));
      out.append("><flag contact=\"disable\"/></option>");
      out.append(line.substr(close + 2));
      option_done = true;
      continue;
    }
    out.append(line);
  }
  if (!option_done) throw std::logic_error("welded_xml: the model has no <option/> line");
  return out;
}

}  // namespace csro::envs::mujoco
