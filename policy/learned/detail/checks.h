#pragma once
// Always-on demands shared by the observation builders and the rewards (internal): cheap integer
// compares that keep fixed arrays and span writes in bounds even when a caller skipped the
// config's validation. The messages are built in cold, out-of-line functions so that the checks
// inline to a compare and a branch.

#include <stdexcept>
#include <string>

#include "model/model.h"
#include "sim/batch_state.h"

namespace policy::detail {

[[noreturn]] inline void Fail(const std::string& what) { throw std::invalid_argument(what); }

[[noreturn, gnu::cold, gnu::noinline]] inline void FailIndex(const char* fn, const char* field,
                                                             int value, int size) {
  Fail(std::string(fn) + ": " + field + " = " + std::to_string(value) + ": must be in [0, " +
       std::to_string(size) + ")");
}

inline void CheckIndex(const char* fn, const char* field, int value, int size) {
  if (value < 0 || value >= size) [[unlikely]] FailIndex(fn, field, value, size);
}

inline void CheckCommon(const char* fn, const model::Model& model, const sim::BatchState& state,
                        int env) {
  state.CheckModel(model);
  CheckIndex(fn, "env", env, state.num_envs());
}

}  // namespace policy::detail
