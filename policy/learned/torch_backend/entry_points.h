#pragma once
// The functions libtihdp_learned.so exports through its table (policy/learned/backend.h).
// Torch-free declarations; the definitions are in this folder's torch translation units.
#include <filesystem>
#include <memory>

#include "model/model.h"
#include "policy/learned/loaded_policy.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"

namespace policy::torch_backend {

std::unique_ptr<Trainer> MakeTrainer(const model::Model& model, const TrainConfig& config);
std::unique_ptr<Trainer> ResumeTrainer(const model::Model& model,
                                       const std::filesystem::path& checkpoint);
PolicyInfo ReadPolicyInfo(const std::filesystem::path& path);
std::shared_ptr<const LoadedPolicy> LoadPolicy(const std::filesystem::path& path);
std::unique_ptr<TeamPolicy> MakeLearnedTeam(const TeamSpec& spec, const model::Model& model,
                                            int num_envs);

}  // namespace policy::torch_backend
