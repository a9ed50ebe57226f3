#include "envs/ode/humanoid_dir.hpp"

#include <cmath>
#include <numbers>

namespace csro::envs::ode {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct JointRow {
  int child, parent;
  Vec3 anchor, axis;
  double lo, hi, k, d, a, gear;
  int actuator;
};

}  // namespace

RobotSpec3d HumanoidRobot::spec() {
  RobotSpec3d s;
  s.ode_body_count = 18;
  s.density = 1000.0;
  s.margin = 0.001;
  s.floor_friction = 1.0;   // max(floor 1, geoms 1)
  s.self_collision = true;  // contype = conaffinity = 1; body-body contacts are condim 1 (mu 0)
  s.contact_mass = 10.0;
  s.substeps = 6;  // spec 7.5: 6 x 2.5 ms per 0.015 s control period
  s.substep = 0.0025;
  s.actuator_count = HumanoidDir::kActDim;
  s.root_origin = {0.0, 0.0, 1.4};
  // MuJoCo bodies (0-based): torso, lwaist, pelvis, right thigh/shin/foot, left thigh/shin/foot,
  // right upper/lower arm, left upper/lower arm; ODE bodies: see the joint rows below
  s.mj_to_ode = {0, 2, 3, 6, 7, 7, 10, 11, 11, 13, 14, 16, 17};
  auto capsule = [&](int body, Vec3 a, Vec3 b, double r) {
    s.geoms.push_back({false, a, b, r, body});
  };
  auto sphere = [&](int body, Vec3 a, double r) { s.geoms.push_back({true, a, {}, r, body}); };
  capsule(0, {0, -.07, 1.4}, {0, .07, 1.4}, .07);                // torso1
  sphere(0, {0, 0, 1.59}, .09);                                  // head
  capsule(0, {-.01, -.06, 1.28}, {-.01, .06, 1.28}, .06);        // uwaist
  capsule(1, {-.01, -.06, 1.14}, {-.01, .06, 1.14}, .06);        // lwaist
  capsule(2, {-.0293, -.07, .9748}, {-.0293, .07, .9748}, .09);  // butt
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? -1.0 : 1.0;  // right, left
    const int base = 3 + 3 * side;
    capsule(base, {-.009, .1 * y, .935}, {-.0063, .09 * y, .595}, .06);
    capsule(base + 1, {-.0058, .09 * y, .532}, {-.0034, .09 * y, .232}, .049);
    sphere(base + 2, {-.003, .09 * y, .182}, .075);
  }
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? -1.0 : 1.0;
    const int base = 9 + 2 * side;
    capsule(base, {0, .17 * y, 1.46}, {.16, .33 * y, 1.30}, .04);
    capsule(base + 1, {.19, .34 * y, 1.29}, {.35, .18 * y, 1.45}, .031);
    sphere(base + 1, {.36, .17 * y, 1.46}, .04);
  }
  // spec 3.5, MuJoCo joint order; ODE children 1, 4, 5, 8, 9, 12, 15 are dummies
  const double s6 = std::sqrt(6.0), s2 = std::numbers::sqrt2;
  const JointRow rows[17] = {
      {1, 0, {-.0103, 0, 1.205}, {-.004, 0, 1}, -45, 45, 20, 5, .02, 100, 1},   // abdomen_z
      {2, 1, {-.0103, 0, 1.205}, {0, 1, 0}, -75, 30, 10, 5, .02, 100, 0},       // abdomen_y
      {3, 2, {-.0101, 0, 1.075}, {1, 0, .008}, -35, 35, 10, 5, .02, 100, 2},    // abdomen_x
      {4, 3, {-.009, -.1, .935}, {1, 0, .008}, -25, 5, 10, 5, .01, 100, 3},     // right_hip_x
      {5, 4, {-.009, -.1, .935}, {-.008, 0, 1}, -60, 35, 10, 5, .01, 100, 4},   // right_hip_z
      {6, 5, {-.009, -.1, .935}, {0, 1, 0}, -110, 20, 20, 5, .008, 300, 5},     // right_hip_y
      {7, 6, {-.006, -.09, .552}, {0, -1, 0}, -160, -2, 0, 1, .006, 200, 6},    // right_knee
      {8, 3, {-.009, .1, .935}, {-1, 0, -.008}, -25, 5, 10, 5, .01, 100, 7},    // left_hip_x
      {9, 8, {-.009, .1, .935}, {.008, 0, -1}, -60, 35, 10, 5, .01, 100, 8},    // left_hip_z
      {10, 9, {-.009, .1, .935}, {0, 1, 0}, -110, 20, 20, 5, .01, 300, 9},      // left_hip_y
      {11, 10, {-.006, .09, .552}, {0, -1, 0}, -160, -2, 1, 1, .006, 200, 10},  // left_knee
      {12,
       0,
       {0, -.17, 1.46},
       {2 / s6, 1 / s6, 1 / s6},
       -85,
       60,
       1,
       1,
       .0068,
       25,
       11},  // right_shoulder1
      {13,
       12,
       {0, -.17, 1.46},
       {0, -1 / s2, 1 / s2},
       -85,
       60,
       1,
       1,
       .0051,
       25,
       12},  // right_shoulder2
      {14,
       13,
       {.18, -.35, 1.28},
       {0, -1 / s2, 1 / s2},
       -90,
       50,
       0,
       1,
       .0028,
       25,
       13},  // right_elbow
      {15,
       0,
       {0, .17, 1.46},
       {2 / s6, -1 / s6, 1 / s6},
       -60,
       85,
       1,
       1,
       .0068,
       25,
       14},  // left_shoulder1
      {16,
       15,
       {0, .17, 1.46},
       {0, 1 / s2, 1 / s2},
       -60,
       85,
       1,
       1,
       .0051,
       25,
       15},  // left_shoulder2
      {17,
       16,
       {.18, .35, 1.28},
       {0, -1 / s2, -1 / s2},
       -90,
       50,
       0,
       1,
       .0028,
       25,
       16},  // left_elbow
  };
  for (const JointRow& r : rows) {
    HingeSpec3d h;
    h.child = r.child;
    h.parent = r.parent;
    h.anchor = r.anchor;
    h.axis = r.axis;
    h.lo = r.lo * kDeg;
    h.hi = r.hi * kDeg;
    h.stiffness = r.k;
    h.damping = r.d;
    h.armature = r.a;
    h.gear = r.gear;
    h.actuator = r.actuator;
    s.hinges.push_back(h);
  }
  return s;
}

}  // namespace csro::envs::ode

// the ODE instance is compiled once, here
template class csro::envs::HumanoidDirOn<csro::envs::ode::HumanoidRobot>;
