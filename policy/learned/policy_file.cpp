// Policy-file descriptions (policy_file.h), torch-free; reading and writing the archives is
// in the torch backend (torch_backend/networks.cpp).
#include "policy/learned/policy_file.h"

#include <nlohmann/json.hpp>

#include <stdexcept>

#include "policy/learned/hierarchy.h"
#include "sim/actions.h"

namespace policy {

PolicyInfo ExpectedShapes(const TrainConfig& config, int num_robots, int num_objects) {
  PolicyInfo info;
  info.config = config;
  info.num_robots = num_robots;
  info.num_objects = num_objects;
  info.higher_obs = HigherObsSize(config.method, config.obs, num_robots, num_objects);
  info.higher_outputs = HigherOutputs(config.method, config.obs, num_objects);
  info.lower_obs = LowerObsSize();
  info.lower_outputs = sim::kNumDiscreteActions;
  return info;
}

std::string PolicyInfoToJson(const PolicyInfo& info) {
  nlohmann::ordered_json j;
  j["config"] = nlohmann::ordered_json::parse(TrainConfigToJson(info.config));
  j["scenario"] = info.scenario;
  j["num_robots"] = info.num_robots;
  j["num_objects"] = info.num_objects;
  j["higher_obs"] = info.higher_obs;
  j["higher_outputs"] = info.higher_outputs;
  j["lower_obs"] = info.lower_obs;
  j["lower_outputs"] = info.lower_outputs;
  j["code_version"] = info.code_version;
  j["iteration"] = info.iteration;
  j["env_steps"] = info.env_steps;
  return j.dump(2);
}

PolicyInfo PolicyInfoFromJson(const std::string& text, const std::string& source) {
  PolicyInfo info;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    info.config = TrainConfigFromJson(j.at("config").dump(), source + ": config");
    info.scenario = j.at("scenario").get<std::string>();
    info.num_robots = j.at("num_robots").get<int>();
    info.num_objects = j.at("num_objects").get<int>();
    info.higher_obs = j.at("higher_obs").get<int>();
    info.higher_outputs = j.at("higher_outputs").get<int>();
    info.lower_obs = j.at("lower_obs").get<int>();
    info.lower_outputs = j.at("lower_outputs").get<int>();
    info.code_version = j.at("code_version").get<std::string>();
    info.iteration = j.at("iteration").get<int>();
    info.env_steps = j.at("env_steps").get<long long>();
    // Counts of the training behind the policy: a negative one is a damaged or forged file.
    if (info.iteration < 0 || info.env_steps < 0) {
      throw std::runtime_error(source + ": policy description: " +
                               (info.iteration < 0
                                    ? "iteration = " + std::to_string(info.iteration)
                                    : "env_steps = " + std::to_string(info.env_steps)) +
                               ": must be >= 0");
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": policy description: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return info;
}

std::string NotApplicable(const PolicyInfo& info, const model::Model& model) {
  if (info.config.method != Method::kGlobal) return "";
  if (info.num_robots == model.num_robots && info.num_objects == model.num_objects) return "";
  return "two-layered-global policy trained on N = " + std::to_string(info.num_robots) +
         " robots and M = " + std::to_string(info.num_objects) + " objects; scenario '" +
         model.spec.name + "' has N = " + std::to_string(model.num_robots) +
         ", M = " + std::to_string(model.num_objects);
}

}  // namespace policy
