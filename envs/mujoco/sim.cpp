#include "envs/mujoco/sim.hpp"

#include <cstring>
#include <mutex>
#include <string>

#include "engine/core/error.hpp"

namespace csro::envs::mujoco {
namespace {

// mju_user_error must not return; while a model loads it throws this, caught below. The hook is
// process-global, so loads are serialised and the previous hook is put back afterwards.
struct LoadAbort {};
thread_local std::string t_load_error;
void throw_on_error(const char* msg) {
  t_load_error = msg ? msg : "unknown MuJoCo error";
  throw LoadAbort{};
}
std::mutex g_load_mutex;

[[noreturn]] void fail(std::string_view what, const std::string& message) {
  ErrorInfo info;
  info.key = "env.mujoco." + std::string(what);
  info.expected = "an MJCF model MuJoCo " + std::string(mj_versionString()) + " compiles";
  info.found = message;
  info.exit_code = 1;
  throw Error(std::move(info));
}

}  // namespace

Sim::Sim(std::string_view xml, std::string_view what) {
  if (mj_version() != mjVERSION_HEADER)
    fail(what, "libmujoco " + std::to_string(mj_version()) + " with headers " +
                   std::to_string(mjVERSION_HEADER));
  // the VFS is ~2 MB of file names: on the heap, set-up only; its file buffers go on every path
  struct VfsFree {
    void operator()(mjVFS* v) const noexcept {
      mj_deleteVFS(v);
      delete v;
    }
  };
  std::unique_ptr<mjVFS, VfsFree> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const std::string file = std::string(what) + ".xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(xml.size())) != 0)
    fail(what, "VFS refused the model");
  const int slot = mj_findFileVFS(vfs.get(), file.c_str());
  if (slot < 0) fail(what, "VFS lost the model");
  std::memcpy(vfs->filedata[slot], xml.data(), xml.size());

  std::string message;
  {
    const std::lock_guard lock(g_load_mutex);
    void (*previous)(const char*) = mju_user_error;
    mju_user_error = throw_on_error;
    char error[1000] = "";
    try {
      m_.reset(mj_loadXML(file.c_str(), vfs.get(), error, sizeof error));
      if (m_) {
        nominal_.reset(mj_copyModel(nullptr, m_.get()));
        d_.reset(mj_makeData(m_.get()));
        if (d_)
          mj_forward(m_.get(),
                     d_.get());  // inside the hook: a stack too small for the model errors here
      } else {
        message = error[0] ? error : "mj_loadXML failed";
      }
    } catch (const LoadAbort&) {
      message = t_load_error;
    }
    mju_user_error = previous;
  }
  if (!message.empty() || !m_ || !nominal_ || !d_)
    fail(what, message.empty() ? "allocation failed" : message);
}

void Sim::reset(std::span<const double> qpos, std::span<const double> qvel) noexcept {
  mjModel* m = m_.get();
  mjData* d = d_.get();
  mj_resetData(m, d);
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos[static_cast<std::size_t>(i)];
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = qvel[static_cast<std::size_t>(i)];
  mj_forward(m, d);
}

void Sim::set_state(std::span<const float> qpos, std::span<const float> qvel) noexcept {
  mjData* d = d_.get();
  for (int i = 0; i < m_->nq; ++i) d->qpos[i] = qpos[static_cast<std::size_t>(i)];
  for (int i = 0; i < m_->nv; ++i) d->qvel[i] = qvel[static_cast<std::size_t>(i)];
  mj_forward(m_.get(), d);
}

void Sim::get_state(std::span<float> qpos, std::span<float> qvel) const noexcept {
  const mjData* d = d_.get();
  for (int i = 0; i < m_->nq; ++i)
    qpos[static_cast<std::size_t>(i)] = static_cast<float>(d->qpos[i]);
  for (int i = 0; i < m_->nv; ++i)
    qvel[static_cast<std::size_t>(i)] = static_cast<float>(d->qvel[i]);
}

void Sim::step(int frame_skip) noexcept {
  for (int k = 0; k < frame_skip; ++k) mj_step(m_.get(), d_.get());
}

}  // namespace csro::envs::mujoco
