// Policy descriptions (policy/learned/policy_file.h), torch-free: the JSON round trip and the
// fields it refuses.
#include "policy/learned/policy_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace policy {
namespace {

using ::testing::HasSubstr;

std::string FromJsonError(const PolicyInfo& info) {
  try {
    PolicyInfoFromJson(PolicyInfoToJson(info), "policy file 'p.pt'");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PolicyInfoJsonTest, RoundTripsAndRefusesNegativeTrainingCounts) {
  PolicyInfo info = ExpectedShapes(TrainConfig{}, 3, 4);
  info.scenario = "train";
  info.iteration = 466;
  info.env_steps = 1000;
  const PolicyInfo back = PolicyInfoFromJson(PolicyInfoToJson(info), "p");
  EXPECT_EQ(back.iteration, 466);
  EXPECT_EQ(back.env_steps, 1000);
  EXPECT_EQ(back.higher_obs, info.higher_obs);
  info.iteration = 0;
  info.env_steps = 0;
  EXPECT_EQ(FromJsonError(info), "(no error)");  // an untrained policy

  info.iteration = -3;
  EXPECT_EQ(FromJsonError(info),
            "policy file 'p.pt': policy description: iteration = -3: must be >= 0");
  info.iteration = 2;
  info.env_steps = -1;
  EXPECT_EQ(FromJsonError(info),
            "policy file 'p.pt': policy description: env_steps = -1: must be >= 0");
}

}  // namespace
}  // namespace policy
