#include "policy/learned/backend.h"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "policy/learned/learned_team.h"
#include "sim/transport.h"

#ifndef TIHDP_LEARNED_BACKEND
#define TIHDP_LEARNED_BACKEND "libtihdp_learned.so"
#endif

namespace policy {
namespace detail {
namespace {

const BackendApi* Load() {
  const char* env = std::getenv("TIHDP_LEARNED_BACKEND");
  const std::string path = env != nullptr && *env != '\0' ? env : TIHDP_LEARNED_BACKEND;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw std::runtime_error("cannot load the learned-policy backend '" + path + "': " +
                             (err ? err : "unknown error") +
                             " (build the target tihdp_learned, or set TIHDP_LEARNED_BACKEND)");
  }
  using Entry = const BackendApi* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "tihdp_learned_backend"));
  if (entry == nullptr) {
    throw std::runtime_error("learned-policy backend '" + path +
                             "' has no tihdp_learned_backend()");
  }
  const BackendApi* api = entry();
  if (api == nullptr || api->abi != kBackendAbi || api->layout != kBackendLayout) {
    throw std::runtime_error("learned-policy backend '" + path + "' was built for ABI " +
                             std::to_string(api ? api->abi : -1) + ", this program needs " +
                             std::to_string(kBackendAbi) + " (rebuild)");
  }
  return api;
}

}  // namespace

const BackendApi& Backend() {
  static const BackendApi* api = Load();  // a failed load throws and is retried next call
  return *api;
}

}  // namespace detail

namespace {

// Training logs COR per iteration (sim/transport.h): a scenario without it is refused up front.
void RequireCor(const model::Model& model) {
  if (const std::string why = sim::NoCorReason(model); !why.empty()) {
    throw std::invalid_argument("cannot train on it: " + why);
  }
}

}  // namespace

std::unique_ptr<Trainer> MakeTrainer(const model::Model& model, const TrainConfig& config) {
  RequireCor(model);
  return detail::Backend().make_trainer(model, config);
}

std::unique_ptr<Trainer> ResumeTrainer(const model::Model& model,
                                       const std::filesystem::path& checkpoint) {
  RequireCor(model);
  return detail::Backend().resume_trainer(model, checkpoint);
}

PolicyInfo ReadPolicyInfo(const std::filesystem::path& path) {
  return detail::Backend().read_policy_info(path);
}

std::shared_ptr<const LoadedPolicy> LoadPolicy(const std::filesystem::path& path) {
  return detail::Backend().load_policy(path);
}

std::unique_ptr<TeamPolicy> MakeLearnedTeam(const TeamSpec& spec, const model::Model& model,
                                            int num_envs) {
  return detail::Backend().make_learned_team(spec, model, num_envs);
}

}  // namespace policy
