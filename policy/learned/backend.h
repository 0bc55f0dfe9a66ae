#pragma once
// The torch half of the learned policies lives in a shared library, libtihdp_learned.so
// (policy/learned/torch_backend/), loaded with dlopen on first use. Loading libtorch costs
// about 1.1 s per process (its operator registry is built at load time, measured); linked
// into every program, that cost fell on every test process and every `tihdp` call, used
// torch or not. Through this table only trainers, learned teams and policy-file reads pay it.
//
// Where the library is: $TIHDP_LEARNED_BACKEND if set, else the path the build wrote into
// this library (the build tree's libtihdp_learned.so). The loaded table is kept for the
// process's lifetime (a function-local static: loaded once, immutable after).
#include <filesystem>
#include <memory>

#include "model/model.h"
#include "policy/learned/loaded_policy.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"

namespace policy::detail {

inline constexpr int kBackendAbi = 2;
/// The layouts of the types that cross the dlopen boundary, compiled into both sides: a
/// backend from another build whose structs differ is refused instead of misread.
inline constexpr std::size_t kBackendLayout = sizeof(model::Model) * 1000003u +
                                              sizeof(TrainConfig) * 10007u +
                                              sizeof(TeamSpec) * 101u + sizeof(PolicyInfo) +
                                              sizeof(LoadedPolicy) * 7u;

struct BackendApi {
  int abi = 0;
  std::size_t layout = 0;
  std::unique_ptr<Trainer> (*make_trainer)(const model::Model&, const TrainConfig&) = nullptr;
  std::unique_ptr<Trainer> (*resume_trainer)(const model::Model&,
                                             const std::filesystem::path&) = nullptr;
  PolicyInfo (*read_policy_info)(const std::filesystem::path&) = nullptr;
  std::shared_ptr<const LoadedPolicy> (*load_policy)(const std::filesystem::path&) = nullptr;
  std::unique_ptr<TeamPolicy> (*make_learned_team)(const TeamSpec&, const model::Model&,
                                                   int) = nullptr;
};

/// The backend's table. @throws std::runtime_error naming the library and dlerror() if it
/// cannot be loaded or was built for another ABI.
const BackendApi& Backend();

}  // namespace policy::detail

/// Defined by libtihdp_learned.so.
extern "C" const policy::detail::BackendApi* tihdp_learned_backend();
