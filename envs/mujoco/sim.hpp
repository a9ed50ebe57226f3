// One MuJoCo 2.2.2 simulation: the model compiled once from an embedded MJCF string (through
// MuJoCo's virtual file system, no files), an untouched copy of it for per-task parameters, and
// one mjData. After construction nothing allocates: MuJoCo steps inside mjData's own arena.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include <mujoco/mujoco.h>

#include "envs/env.hpp"

namespace csro::envs::mujoco {

class Sim {
 public:
  // Compiles `xml`; a bad model (or any MuJoCo error while loading) throws csro::Error naming
  // `what` and MuJoCo's message.
  Sim(std::string_view xml, std::string_view what);

  mjModel* model() noexcept { return m_.get(); }
  const mjModel* model() const noexcept { return m_.get(); }
  // the model as compiled, for restoring parameters a task overwrote
  const mjModel* nominal() const noexcept { return nominal_.get(); }
  mjData* data() noexcept { return d_.get(); }
  const mjData* data() const noexcept { return d_.get(); }
  int nq() const noexcept { return m_->nq; }
  int nv() const noexcept { return m_->nv; }

  // gym's reset: mj_resetData, write qpos/qvel (MuJoCo order, nq/nv values), mj_forward.
  void reset(std::span<const double> qpos, std::span<const double> qvel) noexcept;
  // gym's set_state: overwrite qpos/qvel mid-episode (time and ctrl stay), then mj_forward.
  void set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept;
  void get_state(std::span<float> qpos, std::span<float> qvel) const noexcept;
  // frame_skip mj_step calls with the current d->ctrl (no mj_rnePostConstraint: cfrc_ext stays 0)
  void step(int frame_skip) noexcept;

 private:
  struct ModelFree {
    void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
  };
  struct DataFree {
    void operator()(mjData* d) const noexcept { mj_deleteData(d); }
  };
  std::unique_ptr<mjModel, ModelFree> m_, nominal_;
  std::unique_ptr<mjData, DataFree> d_;
};

}  // namespace csro::envs::mujoco
