// ODE's global and per-thread set-up. Every ODE env calls ensure_ode_ready() in its constructor
// and before it steps on a new thread: dInitODE2 runs once per process, and each thread that
// collides or steps gets ODE's thread-local data (collection runs agents on a pool's threads).
#pragma once

namespace csro::envs::ode {

void ensure_ode_ready() noexcept;

}  // namespace csro::envs::ode
