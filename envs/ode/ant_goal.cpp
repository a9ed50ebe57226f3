#include "envs/ode/ant_goal.hpp"

#include <cmath>
#include <numbers>

namespace csro::envs::ode {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kZ = 0.75;  // torso height at qpos0; every leg is horizontal there

}  // namespace

RobotSpec3d AntRobot::spec() {
  RobotSpec3d s;
  s.ode_body_count = 9;
  s.density = 5.0;
  s.margin = 0.01;  // MuJoCo's geom margin: the ant rests about 1 cm up
  s.floor_friction = 1.0;
  s.self_collision = false;  // conaffinity 0: robot-floor only
  s.contact_mass = 0.25;     // about a quarter of the ant per foot
  // MuJoCo's joint-space armature (a = 1 on every hinge, ~1000x the links' own inertia); lumped
  // into the links (spec 7.3 B) it lets the hips spin the light torso, and random actions carry
  // the ant 14 m in 10 s where MuJoCo's goes 2 m (README_3d.md, "Armature").
  s.armature = Armature::joint;
  // 8 x 6.25 ms per 0.05 s control period, where spec 7.5 says 20 x 2.5 ms (MuJoCo: 5 x 10 ms
  // with RK4): the joint rows make each dWorldStep ~1.5x dearer, and 8 meets issue 6's 6000 env
  // steps/s on one core with room (9 is at the line; README_3d.md, "Sub-steps").
  s.substeps = 8;
  s.substep = 0.05 / 8;
  s.actuator_count = AntGoal::kActDim;
  s.root_origin = {0.0, 0.0, kZ};
  s.mj_to_ode.push_back(0);
  s.geoms.push_back({true, {0.0, 0.0, kZ}, {}, 0.25, 0});  // torso sphere
  // legs 1..4 = front_left (+,+), front_right (-,+), back (-,-), right_back (+,-) (spec 3.4)
  constexpr double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
  // ankle axes and ranges (deg) per leg; hips all about +z in [-30, 30]
  constexpr double ax[4] = {-1, 1, -1, 1};
  constexpr double lo[4] = {30, -70, -70, 30}, hi[4] = {70, -30, -30, 70};
  constexpr int hip_act[4] = {2, 4, 6, 0};  // actuators (hip_4, ankle_4, hip_1, ankle_1, ...)
  for (int l = 0; l < 4; ++l) {
    const int leg = 1 + 3 * l, aux = leg + 1, shin = leg + 2;  // MuJoCo bodies, 0-based
    const int thigh_ode = 1 + 2 * l, shin_ode = 2 + 2 * l;
    s.mj_to_ode.push_back(0);  // the *_leg body is welded to the torso
    s.mj_to_ode.push_back(thigh_ode);
    s.mj_to_ode.push_back(shin_ode);
    const Vec3 p0{0.0, 0.0, kZ}, p1{0.2 * sx[l], 0.2 * sy[l], kZ}, p2{0.4 * sx[l], 0.4 * sy[l], kZ},
        p3{0.8 * sx[l], 0.8 * sy[l], kZ};
    s.geoms.push_back({false, p0, p1, 0.08, leg});
    s.geoms.push_back({false, p1, p2, 0.08, aux});
    s.geoms.push_back({false, p2, p3, 0.08, shin});
    HingeSpec3d hip;
    hip.child = thigh_ode;
    hip.parent = 0;
    hip.anchor = p1;
    hip.axis = {0.0, 0.0, 1.0};
    hip.lo = -30 * kDeg;
    hip.hi = 30 * kDeg;
    hip.damping = 1.0;
    hip.armature = 1.0;
    hip.gear = 150.0;
    hip.actuator = hip_act[l];
    HingeSpec3d ankle = hip;
    ankle.child = shin_ode;
    ankle.parent = thigh_ode;
    ankle.anchor = p2;
    ankle.axis = {ax[l] / std::numbers::sqrt2, 1.0 / std::numbers::sqrt2, 0.0};
    ankle.lo = lo[l] * kDeg;
    ankle.hi = hi[l] * kDeg;
    ankle.actuator = hip_act[l] + 1;
    s.hinges.push_back(hip);
    s.hinges.push_back(ankle);
  }
  return s;
}

}  // namespace csro::envs::ode

// the ODE instance is compiled once, here
template class csro::envs::AntGoalOn<csro::envs::ode::AntRobot>;
