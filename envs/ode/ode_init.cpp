#include "envs/ode/ode_init.hpp"

#include <mutex>

#include <ode/ode.h>

namespace csro::envs::ode {

void ensure_ode_ready() noexcept {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

}  // namespace csro::envs::ode

namespace csro::envs::ode {

WorldThreading::~WorldThreading() {
  if (impl_ != nullptr) dThreadingFreeImplementation(impl_);
}

void WorldThreading::attach(dWorldID world) {
  impl_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(impl_), impl_);
}

}  // namespace csro::envs::ode
