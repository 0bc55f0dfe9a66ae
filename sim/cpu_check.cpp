// Built for plain x86-64 and only into 16-lane builds (sim/CMakeLists.txt): those are compiled
// for AVX-512 throughout, so on a CPU without it any function might stop with SIGILL. This
// runs before main() and static constructors of other files (priority 101) and says why.

#include <cstdio>
#include <cstdlib>

extern "C" __attribute__((constructor(101))) void tihdp_require_avx512() {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx512f")) {
    std::fputs(
        "this program was built with TIHDP_LANES=16 (AVX-512), but this CPU has no AVX-512F; "
        "rebuild with -DTIHDP_LANES=8\n",
        stderr);
    std::_Exit(70);
  }
}
