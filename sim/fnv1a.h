#pragma once
// FNV-1a over the bytes of values: the bitwise fingerprint the determinism checks use
// (sim::StateHash, and the per-env hashes of the tests). Bytes, not values: -0.0f and +0.0f
// differ, as do two NaNs with other payloads.

#include <cstdint>
#include <cstring>

namespace sim {

class Fnv1a {
 public:
  template <typename T>
  void Add(const T& v) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    for (unsigned char b : bytes) {
      h_ ^= b;
      h_ *= 1099511628211ull;
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

}  // namespace sim
