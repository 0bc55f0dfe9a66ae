#pragma once
// The policy file (runs/NAME/policy.pt, policies/*.pt): a torch archive with the two actors
// and a JSON description of everything needed to run them and to say where they came from.
// Torch-free interface.
//
// Archive keys: "format" = "tihdp-policy-v1", "info" = PolicyInfo as JSON, "actor_hi",
// "actor_lo" (module parameters). The critics and optimizer state live only in checkpoints.
#include <cstdint>
#include <filesystem>
#include <string>

#include "model/model.h"
#include "policy/learned/train_config.h"

namespace policy {

inline constexpr const char* kPolicyFormat = "tihdp-policy-v1";

struct PolicyInfo {
  TrainConfig config;            ///< Method, observation config, network sizes, k_phi, ...
  std::string scenario;          ///< Name of the training scenario.
  int num_robots = 0;            ///< N and M of the training scenario.
  int num_objects = 0;
  int higher_obs = 0;            ///< Input and output sizes of the actors.
  int higher_outputs = 0;
  int lower_obs = 0;
  int lower_outputs = 0;
  std::string code_version;      ///< git describe of the trainer that wrote it.
  int iteration = 0;             ///< Training iterations and env-steps behind it.
  long long env_steps = 0;
};

/// The sizes an actor pair for `config` on a scenario with N robots and M objects has.
PolicyInfo ExpectedShapes(const TrainConfig& config, int num_robots, int num_objects);

/// Reads only the description (format, fields, shapes), not the actors: policy::LoadPolicy
/// (loaded_policy.h) reads and checks the whole file. @throws std::runtime_error "policy file
/// 'P': ..." naming what is wrong (missing, not a torch archive, another format, a field).
PolicyInfo ReadPolicyInfo(const std::filesystem::path& path);

/// Empty if the policy runs on `model`; otherwise why not, for a "not applicable" cell: the
/// two-layered-global policy needs the N and M it was trained on.
std::string NotApplicable(const PolicyInfo& info, const model::Model& model);

std::string PolicyInfoToJson(const PolicyInfo& info);
/// @throws std::runtime_error naming `source` and the field.
PolicyInfo PolicyInfoFromJson(const std::string& text, const std::string& source);

}  // namespace policy
