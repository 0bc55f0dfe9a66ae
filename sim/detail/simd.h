#pragma once
// One block of kLanes float lanes, one per environment (GCC/Clang vector extensions); kLanes
// is 8 (AVX2) or 16 (AVX-512), chosen at build time (TIHDP_LANES, see sim/batch_state.h).
// The names say f8/m8 for history; they are one block wide. The simulator runs the same IEEE
// operations in every lane, so a lane's result does not depend on its neighbours or on the
// block width (the solver keeps masked lanes exactly unchanged, see solver.cpp).

#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "sim/batch_state.h"

#if TIHDP_LANES == 16 && (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
#error "TIHDP_LANES=16 needs AVX-512F: build with -march=x86-64-v4 (the default for 16 lanes)"
#endif

namespace sim::detail {

typedef float f8 __attribute__((vector_size(kLanes * sizeof(float))));
typedef std::int32_t m8 __attribute__((vector_size(kLanes * sizeof(std::int32_t))));
static_assert(sizeof(f8) == kLanes * sizeof(float), "one f8 holds one block of environments");

inline f8 Load(const float* p) {
  f8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(float* p, const f8& v) { std::memcpy(p, &v, sizeof v); }
inline f8 Splat(float x) {
  return [x]<std::size_t... I>(std::index_sequence<I...>) {
    return f8{((void)I, x)...};
  }(std::make_index_sequence<kLanes>{});
}
/// Lane k: mask[k] ? a[k] : b[k] (masks are all ones or all zeros per lane).
inline f8 Select(m8 mask, f8 a, f8 b) { return mask ? a : b; }
// a < b ? a : b is exactly x86's minps (and a > b ? a : b maxps), signed zeros included.
inline f8 Min(f8 a, f8 b) { return Select(a < b, a, b); }
inline f8 Max(f8 a, f8 b) { return Select(a > b, a, b); }
inline f8 Clamp(f8 x, f8 lo, f8 hi) { return Min(Max(x, lo), hi); }
inline f8 Sqrt(f8 x) {
#if TIHDP_LANES == 8 && defined(__AVX__)
  return _mm256_sqrt_ps(x);
#else
  // 16 lanes: GCC 12 turns this loop into one vsqrtps zmm (_mm512_sqrt_ps draws a false
  // -Wmaybe-uninitialized). IEEE sqrt is correctly rounded: same bits either way.
  f8 r;
  for (int k = 0; k < kLanes; ++k) r[k] = __builtin_sqrtf(x[k]);
  return r;
#endif
}
/// True if any lane of the mask is set.
inline bool Any(m8 m) {
#if TIHDP_LANES == 16 && defined(__AVX512F__)
  const __m512i v = reinterpret_cast<__m512i>(m);
  return _mm512_test_epi32_mask(v, v) != 0;
#elif TIHDP_LANES == 8 && defined(__AVX__)
  const __m256i v = reinterpret_cast<__m256i>(m);
  return !_mm256_testz_si256(v, v);
#else
  std::int32_t acc = 0;
  for (int k = 0; k < kLanes; ++k) acc |= m[k];
  return acc != 0;
#endif
}

}  // namespace sim::detail
