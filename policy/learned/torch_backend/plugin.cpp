// The entry table of libtihdp_learned.so (policy/learned/backend.h).
#include "policy/learned/backend.h"
#include "policy/learned/torch_backend/entry_points.h"

extern "C" const policy::detail::BackendApi* tihdp_learned_backend() {
  static const policy::detail::BackendApi api{
      .abi = policy::detail::kBackendAbi,
      .layout = policy::detail::kBackendLayout,
      .make_trainer = &policy::torch_backend::MakeTrainer,
      .resume_trainer = &policy::torch_backend::ResumeTrainer,
      .read_policy_info = &policy::torch_backend::ReadPolicyInfo,
      .load_policy = &policy::torch_backend::LoadPolicy,
      .make_learned_team = &policy::torch_backend::MakeLearnedTeam,
  };
  return &api;
}
