#pragma once
// Eight float lanes, one per environment (GCC/Clang vector extensions). The simulator runs the
// same IEEE operations in every lane, so a lane's result does not depend on its neighbours.

#include <cstdint>
#include <cstring>

#include "sim/batch_state.h"

namespace sim::detail {

typedef float f8 __attribute__((vector_size(32)));
typedef std::int32_t m8 __attribute__((vector_size(32)));
static_assert(sizeof(f8) == kLanes * sizeof(float), "one f8 holds one block of environments");

inline f8 Load(const float* p) {
  f8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(float* p, const f8& v) { std::memcpy(p, &v, sizeof v); }
inline f8 Splat(float x) { return f8{x, x, x, x, x, x, x, x}; }
inline f8 Select(m8 mask, f8 a, f8 b) {
  return reinterpret_cast<f8>((mask & reinterpret_cast<m8>(a)) | (~mask & reinterpret_cast<m8>(b)));
}
inline f8 Min(f8 a, f8 b) { return Select(a < b, a, b); }
inline f8 Max(f8 a, f8 b) { return Select(a > b, a, b); }
inline f8 Clamp(f8 x, f8 lo, f8 hi) { return Min(Max(x, lo), hi); }
inline f8 Sqrt(f8 x) {
  f8 r;
  for (int k = 0; k < kLanes; ++k) r[k] = __builtin_sqrtf(x[k]);
  return r;
}
inline bool Any(m8 m) {
  std::int32_t acc = 0;
  for (int k = 0; k < kLanes; ++k) acc |= m[k];
  return acc != 0;
}

}  // namespace sim::detail
