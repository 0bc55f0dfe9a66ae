#pragma once
// The floating-point environment the simulator runs in, whatever the caller's.
//
// x86 cores can be many times slower on denormal floats (measured: ~6x for this solver on an
// Intel Xeon; AMD cores barely notice), and the solver makes them all the time: velocities
// and impulses of bodies coming to rest decay toward zero. Physics engines therefore run their
// step with flush-to-zero (FTZ: denormal results become 0) and denormals-are-zero (DAZ:
// denormal inputs read as 0), and restore the caller's mode afterwards (PhysX: PxSIMDGuard).
//
// Setting the mode is also what makes results independent of the caller: with the caller's
// MXCSR, a caller that had FTZ set (e.g. a library built with -ffast-math, which sets it at
// start-up) or another rounding mode would get other bits. So the guard loads one fixed
// control word rather than or-ing bits into the caller's.
//
// Every thread that runs simulator code needs its own guard: MXCSR is per thread, and a pool
// thread inherits the mode of whoever created it, not of whoever calls Step now.

#include <cstdint>

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define TIHDP_FP_ENV_X86 1
#else
#define TIHDP_FP_ENV_X86 0
#endif

namespace sim {

/// True if this build controls the floating-point environment (x86 only; elsewhere the
/// guard does nothing and results follow the platform's default mode).
inline constexpr bool kFpEnvControlled = TIHDP_FP_ENV_X86 != 0;

#if TIHDP_FP_ENV_X86
/// The MXCSR the simulator runs with: all exceptions masked (0x1f80, the power-on default),
/// round to nearest, flush-to-zero (bit 15) and denormals-are-zero (bit 6); no status flags.
inline constexpr std::uint32_t kSimMxcsr = 0x1f80u | 0x8000u | 0x0040u;
#endif

/// RAII: sets the simulator's floating-point mode on this thread for the guard's lifetime and
/// restores the previous control/status word exactly (including its sticky exception flags;
/// flags raised inside the guard are dropped with it). Nests. Cheap (two ldmxcsr/stmxcsr).
class FpEnvGuard {
 public:
  FpEnvGuard() {
#if TIHDP_FP_ENV_X86
    saved_ = _mm_getcsr();
    _mm_setcsr(kSimMxcsr);
#endif
  }
  ~FpEnvGuard() {
#if TIHDP_FP_ENV_X86
    _mm_setcsr(saved_);
#endif
  }
  FpEnvGuard(const FpEnvGuard&) = delete;
  FpEnvGuard& operator=(const FpEnvGuard&) = delete;

 private:
  [[maybe_unused]] std::uint32_t saved_ = 0;
};

}  // namespace sim
