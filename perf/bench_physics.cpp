// What issue 20's env targets would cost in fidelity: the planar cheetah's physics (a control
// period, random actions) on ODE at fewer sub-steps and on Box2D at fewer solver iterations or
// with the armature lumped, each as a ratio to MuJoCo 2.2.2's rate on the same robot in this run,
// beside two fidelity figures: the worst relative error of the cheetah's two welded-torso joint
// traces (envs/planar/joint_traces.hpp, spec 4.6) and the largest hinge anchor gap over a
// random-action run. The defaults are the first row of each backend; nothing here changes them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/rng.hpp"
#include "envs/box2d/planar_robot.hpp"
#include "envs/ode/planar_robot.hpp"
#include "envs/planar/joint_traces.hpp"
#include "perf/bench.hpp"
#if CSRO_HAVE_MUJOCO
#include "envs/mujoco/robots.hpp"
#endif

namespace csro::perf {
namespace {

constexpr int kEpisode = 200;   // control periods from qpos0, as the cheetah env's episodes
constexpr int kGapSteps = 4000;  // the untimed run that measures the anchor gap

struct Variant {
  std::string name, setting;
  double rate = 0.0, trace_err = 0.0, gap = 0.0;
};

// control periods per second of `robot` on random actions, restarting from qpos0 every kEpisode
template <class Robot>
double control_rate(const Options& opt, Robot& robot) {
  Rng rng(11, "perf.physics", 0);
  std::vector<std::array<float, 6>> ctrl(4096);
  for (auto& c : ctrl)
    for (float& x : c) x = rng.uniform(-1.0f, 1.0f);  // the ctrl range is [-1, 1]
  std::array<float, 9> q0{}, v0{};
  robot.set_state(q0, v0);
  std::size_t next = 0;
  int in_episode = 0;
  const Timing t = measure(opt, [&] {
    robot.step(ctrl[next++ % ctrl.size()]);
    if (++in_episode == kEpisode) {
      in_episode = 0;
      robot.set_state(q0, v0);
    }
  });
  return 1e6 / t.median_us;
}

template <class Robot>
double max_gap(Robot& robot) {
  Rng rng(12, "perf.physics.gap", 0);
  std::array<float, 9> q0{}, v0{};
  double gap = 0.0;
  for (int i = 0; i < kGapSteps; ++i) {
    if (i % kEpisode == 0) robot.set_state(q0, v0);
    std::array<float, 6> c{};
    for (float& x : c) x = rng.uniform(-1.0f, 1.0f);
    robot.step(c);
    gap = std::max(gap, static_cast<double>(robot.max_joint_gap()));
  }
  return gap;
}

// worst |q - MuJoCo| / |MuJoCo| over the cheetah's trace entries
template <class Robot>
double trace_error(const typename Robot::Options& options) {
  double worst = 0.0;
  for (const envs::JointTrace& tr : envs::kJointTraces) {
    if (tr.model != &envs::kCheetah) continue;
    const std::array<float, 4> q = envs::joint_response<Robot>(tr, options);
    for (std::size_t k = 0; k < q.size(); ++k)
      worst = std::max(worst, std::abs(static_cast<double>(q[k]) - tr.mujoco[k]) /
                                  std::abs(static_cast<double>(tr.mujoco[k])));
  }
  return worst;
}

template <class Robot>
Variant measure_variant(const Options& opt, std::string name, std::string setting,
                        const typename Robot::Options& options) {
  Variant v{std::move(name), std::move(setting)};
  Robot robot(envs::kCheetah, options);
  v.rate = control_rate(opt, robot);
  v.gap = max_gap(robot);
  v.trace_err = trace_error<Robot>(options);
  return v;
}

}  // namespace

void bench_physics(Context& ctx) {
  const std::string key = "physics_cheetah";
  if (!selected(ctx.opt, key)) return;
  std::fprintf(stderr, "  %s\n", key.c_str());
  std::vector<Variant> rows;
  using envs::box2d::Armature;
  struct Box2dSetting {
    Armature armature;
    int velocity_iterations, position_iterations;
  };
  for (const Box2dSetting s : {Box2dSetting{Armature::rotor, 10, 6}, {Armature::rotor, 8, 3},
                               {Armature::rotor, 6, 3}, {Armature::rotor, 5, 2},
                               {Armature::lumped, 10, 6}, {Armature::lumped, 5, 2}}) {
    envs::box2d::RobotOptions o;
    o.armature = s.armature;
    o.velocity_iterations = s.velocity_iterations;
    o.position_iterations = s.position_iterations;
    const std::string armature = s.armature == Armature::rotor ? "rotor" : "lumped";
    const std::string it =
        std::to_string(s.velocity_iterations) + "_" + std::to_string(s.position_iterations);
    rows.push_back(measure_variant<envs::box2d::PlanarRobot>(
        ctx.opt, "box2d_" + armature + "_it" + it,
        armature + " armature, " + std::to_string(s.velocity_iterations) + " / " +
            std::to_string(s.position_iterations) + " iterations",
        o));
  }
  for (const int substeps : {20, 10, 5, 4, 3, 2}) {
    envs::ode::RobotOptions o;
    o.substeps = substeps;
    char setting[64];
    std::snprintf(setting, sizeof setting, "%d sub-steps of %.1f ms", substeps,
                  1e3 * envs::kCheetah.control_dt() / substeps);
    rows.push_back(measure_variant<envs::ode::PlanarRobot>(
        ctx.opt, "ode_s" + std::to_string(substeps), setting, o));
  }
  double mujoco = 0.0;
#if CSRO_HAVE_MUJOCO
  {
    envs::mujoco::PlanarRobot reference(envs::kCheetah);
    mujoco = control_rate(ctx.opt, reference);
    ctx.figures.set(key + "_mujoco_steps_per_s", mujoco);
  }
#endif
  Table table({"cheetah physics", "setting", "control steps/s", "/ mujoco", "trace error",
               "max anchor gap (mm)"});
  for (const Variant& v : rows) {
    const std::string fig = key + "_" + v.name;
    ctx.figures.set(fig + "_steps_per_s", v.rate);
    ctx.figures.set(fig + "_trace_err", v.trace_err);
    ctx.figures.set(fig + "_max_gap_m", v.gap);
    if (mujoco > 0.0) ctx.figures.set(fig + "_vs_mujoco", v.rate / mujoco);
    table.row({v.name, v.setting, fmt_num(v.rate, 0),
               mujoco > 0.0 ? fmt_num(v.rate / mujoco, 2) + "x" : "-",
               fmt_num(100.0 * v.trace_err, 1) + "%", fmt_num(1e3 * v.gap, 1)});
  }
  std::printf(
      "%s(one core; the physics of one control period on random actions, restarted at qpos0"
      " every %d; first row of each backend = its default; trace error: worst |q - MuJoCo| /"
      " |MuJoCo| of the cheetah's welded-torso traces, spec 4.6; gap over %d random control"
      " periods)\n\n",
      (ctx.opt.markdown ? table.markdown() : table.str()).c_str(), kEpisode, kGapSteps);
}

}  // namespace csro::perf
