// What issue 20's env targets would cost in fidelity, for the robots that miss them at their
// defaults. The planar cheetah's physics (a control period, random actions) on ODE at fewer
// sub-steps and on Box2D at fewer solver iterations or with the armature lumped, beside the worst
// relative error of its two welded-torso joint traces (envs/planar/joint_traces.hpp, spec 4.6)
// and the largest hinge anchor gap over a random-action run; and the ODE ant and humanoid envs at
// fewer sub-steps, beside the deviation of their joint traces (envs/ode/joint_traces_3d.hpp) and
// the humanoid's zero-action fall step (spec 4.5). Each rate is a ratio to MuJoCo 2.2.2's on the
// same robot in this run. Each robot's first row is its default (read from its model), and nothing
// here changes them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/rng.hpp"
#include "envs/box2d/planar_robot.hpp"
#include "envs/ode/ant_goal.hpp"
#include "envs/ode/humanoid_dir.hpp"
#include "envs/ode/joint_traces_3d.hpp"
#include "envs/ode/planar_robot.hpp"
#include "envs/planar/joint_traces.hpp"
#include "perf/bench.hpp"
#if CSRO_HAVE_MUJOCO
#include "envs/mujoco/ant_goal.hpp"
#include "envs/mujoco/humanoid_dir.hpp"
#include "envs/mujoco/robots.hpp"
#endif

namespace csro::perf {
namespace {

constexpr int kEpisode = 200;    // control periods from qpos0, as the cheetah env's episodes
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

// env steps per second of E on random actions, a reset when an episode ends (as bench_envs.cpp)
template <class E>
double env_rate(const Options& opt, E& env) {
  Rng rng(13, "perf.physics.3d", 0);
  const envs::UniformSource noise{&rng, uniform01};
  std::vector<typename E::Act> actions(2048);
  for (auto& a : actions)
    for (int i = 0; i < E::kActDim; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
  env.set_task(0);
  env.reset(noise);
  std::size_t next = 0;
  const Timing t = measure(opt, [&] {
    const auto r = env.step(actions[next++ % actions.size()]);
    keep(&r);
    if (r.terminated || r.truncated) env.reset(noise);
  });
  return 1e6 / t.median_us;
}

// worst |q - MuJoCo| over the test's tolerance, per step, of a 3D trace (> 1: the test fails)
template <class E>
double trace_gap(const envs::ode::JointTrace3d& trace, const envs::ode::Robot3dOptions& options) {
  const std::array<float, 4> q = envs::ode::joint_response<E>(trace, options);
  double worst = 0.0;
  for (std::size_t k = 0; k < q.size(); ++k)
    worst = std::max(worst, std::abs(static_cast<double>(q[k]) - trace.mujoco[k]) /
                                static_cast<double>(trace.tolerance[k]));
  return worst;
}

// the env step at which the humanoid, from qpos0 under zero action, is done (MuJoCo: 40)
int humanoid_fall_step(const envs::ode::Robot3dOptions& options) {
  envs::ode::HumanoidDir env(envs::TaskFamily{}, options);
  envs::ode::set_qpos0(env, 1.4f);
  for (int t = 1; t <= 200; ++t)
    if (env.step(envs::ode::HumanoidDir::Act::Zero()).terminated) return t;
  return 0;
}

// the ODE ant and humanoid at sub-step counts, against MuJoCo's env rate in this run
void bench_physics_3d(Context& ctx, const std::string& key) {
  double mujoco_ant = 0.0, mujoco_humanoid = 0.0;
#if CSRO_HAVE_MUJOCO
  {
    envs::mujoco::AntGoal ant{envs::TaskFamily{}};
    mujoco_ant = env_rate(ctx.opt, ant);
    envs::mujoco::HumanoidDir humanoid{envs::TaskFamily{}};
    mujoco_humanoid = env_rate(ctx.opt, humanoid);
  }
#endif
  Table table({"ode 3d robot", "sub-steps", "env steps/s", "/ mujoco", "trace 1: err / tol",
               "trace 2: err / tol", "zero-action fall step"});
  auto row = [&](const std::string& robot, int substeps, double rate, double mujoco, double err1,
                 double err2, int fall) {
    const std::string fig = key + "_" + robot + "_ode_s" + std::to_string(substeps);
    ctx.figures.set(fig + "_steps_per_s", rate);
    if (mujoco > 0.0) ctx.figures.set(fig + "_vs_mujoco", rate / mujoco);
    ctx.figures.set(fig + "_trace1_err_of_tol", err1);
    ctx.figures.set(fig + "_trace2_err_of_tol", err2);
    if (fall > 0) ctx.figures.set(fig + "_fall_step", fall);
    table.row({robot, std::to_string(substeps), fmt_num(rate, 0),
               mujoco > 0.0 ? fmt_num(rate / mujoco, 2) + "x" : "-", fmt_num(err1, 2),
               fmt_num(err2, 2), fall > 0 ? std::to_string(fall) : "-"});
  };
  const int ant_default = envs::ode::AntRobot::spec().substeps;
  for (const int substeps : {ant_default, ant_default - 1, ant_default - 2}) {
    envs::ode::Robot3dOptions o;
    o.substeps = substeps;
    envs::ode::AntGoal env(envs::TaskFamily{}, o);
    row("ant", substeps, env_rate(ctx.opt, env), mujoco_ant,
        trace_gap<envs::ode::AntGoal>(envs::ode::kAntHipTrace, o),
        trace_gap<envs::ode::AntGoal>(envs::ode::kAntAnkleTrace, o), 0);
  }
  const int humanoid_default = envs::ode::HumanoidRobot::spec().substeps;
  for (const int substeps :
       {humanoid_default, humanoid_default - 1, humanoid_default - 2, humanoid_default - 3}) {
    envs::ode::Robot3dOptions o;
    o.substeps = substeps;
    envs::ode::HumanoidDir env(envs::TaskFamily{}, o);
    row("humanoid", substeps, env_rate(ctx.opt, env), mujoco_humanoid,
        trace_gap<envs::ode::HumanoidDir>(envs::ode::kHumanoidKneeTrace, o),
        trace_gap<envs::ode::HumanoidDir>(envs::ode::kHumanoidAbdomenTrace, o),
        humanoid_fall_step(o));
  }
  std::printf(
      "%s(one core; env steps on random actions; first row of each robot = its default; trace 1 /"
      " 2: ant hip / ankle, humanoid knee / abdomen_y, welded torso, spec 4.6: worst |q - MuJoCo|"
      " over the test's tolerance at that step, > 1 fails tests/envs/test_ode_3d.cpp; fall step:"
      " zero action from qpos0, MuJoCo 40, the test accepts 36-44)\n\n",
      (ctx.opt.markdown ? table.markdown() : table.str()).c_str());
}

// the planar cheetah on Box2D and ODE settings, against MuJoCo's control rate in this run
void bench_physics_cheetah(Context& ctx, const std::string& key) {
  std::vector<Variant> rows;
  using envs::box2d::Armature;
  struct Box2dSetting {
    Armature armature;
    int velocity_iterations, position_iterations;
  };
  const Box2dSetting defaults{Armature::rotor, envs::kCheetah.velocity_iterations,
                              envs::kCheetah.position_iterations};
  for (const Box2dSetting s : {defaults,
                               {Armature::rotor, 8, 3},
                               {Armature::rotor, 6, 3},
                               {Armature::rotor, 5, 2},
                               {Armature::lumped, 10, 6},
                               {Armature::lumped, 5, 2}}) {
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
  for (const int substeps : {envs::ode::default_substeps(envs::kCheetah), 10, 5, 4, 3, 2}) {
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

}  // namespace

void bench_physics(Context& ctx) {
  if (selected(ctx.opt, "physics_cheetah")) {
    std::fprintf(stderr, "  physics_cheetah\n");
    bench_physics_cheetah(ctx, "physics_cheetah");
  }
  if (selected(ctx.opt, "physics_3d")) {
    std::fprintf(stderr, "  physics_3d\n");
    bench_physics_3d(ctx, "physics_3d");
  }
}

}  // namespace csro::perf
