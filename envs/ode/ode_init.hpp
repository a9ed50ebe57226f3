// ODE's global and per-thread set-up. Every ODE env calls ensure_ode_ready() in its constructor
// and before it steps on a new thread: dInitODE2 runs once per process, and each thread that
// collides or steps gets ODE's thread-local data (collection runs agents on a pool's threads).
#pragma once

#include <ode/ode.h>

namespace csro::envs::ode {

void ensure_ode_ready() noexcept;

// ODE steps a world through a threading implementation. The default one is shared by every
// world of the process and its (fake, single-thread) sync objects are not thread-safe: two
// worlds stepping on two threads abort in WaitWakeup. So each world gets its own self-threaded
// implementation. Declare it before the world's other handles: as a member it is destroyed
// after the owner's destructor has called dWorldDestroy.
class WorldThreading {
 public:
  WorldThreading() = default;
  WorldThreading(const WorldThreading&) = delete;
  WorldThreading& operator=(const WorldThreading&) = delete;
  ~WorldThreading();
  void attach(dWorldID world);  // right after dWorldCreate

 private:
  dThreadingImplementationID impl_ = nullptr;
};

}  // namespace csro::envs::ode
