// Policy files that do not match: each error names the file and what differs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <limits>
#include <string>

#include "policy/learned/loaded_policy.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/torch_backend/nets.h"

namespace policy {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

PolicyInfo SmallInfo() {
  TrainConfig c;
  c.actor_hidden = {16, 8};
  c.lstm_size = 4;
  PolicyInfo info = ExpectedShapes(c, 3, 4);
  info.scenario = "train";
  return info;
}

std::string Write(const std::string& name, const PolicyInfo& claimed,
                  const nets::PolicyNetworks& nets) {
  const fs::path p = fs::temp_directory_path() /
                     ("tihdp_pf_" + name + "_" + std::to_string(::getpid()) + ".pt");
  torch::serialize::OutputArchive a;
  nets::WritePolicy(a, claimed, nets);
  nets::SaveArchiveAtomically(a, p);
  return p.string();
}

std::string ReadError(const std::string& path) {
  PolicyInfo info;
  try {
    nets::ReadPolicy(path, info);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PolicyFileTest, RoundTripKeepsTheDescription) {
  const PolicyInfo info = SmallInfo();
  const std::string p = Write("ok", info, nets::BuildActors(info));
  PolicyInfo back;
  nets::ReadPolicy(p, back);
  EXPECT_EQ(back.config.actor_hidden, info.config.actor_hidden);
  EXPECT_EQ(back.higher_obs, info.higher_obs);
  EXPECT_EQ(back.scenario, "train");
  fs::remove(p);
}

TEST(PolicyFileTest, ParametersOfAnotherArchitectureAreNamed) {
  const PolicyInfo real = SmallInfo();
  PolicyInfo claimed = real;
  claimed.config.actor_hidden = {32, 8};  // the description lies about the layer sizes
  const std::string p = Write("arch", claimed, nets::BuildActors(real));
  const std::string err = ReadError(p);
  EXPECT_THAT(err, HasSubstr("policy file '" + p + "'"));
  EXPECT_THAT(err, HasSubstr("actor_hi does not match the architecture"));
  fs::remove(p);
}

TEST(PolicyFileTest, SizesThatThisBuildWouldNotProduceAreNamed) {
  PolicyInfo claimed = SmallInfo();
  claimed.higher_obs += 3;
  const std::string p = Write("sizes", claimed, nets::BuildActors(claimed));
  EXPECT_THAT(ReadError(p), HasSubstr("higher_obs = " + std::to_string(claimed.higher_obs) +
                                      ", but method 'tihdp'"));
  fs::remove(p);
}

TEST(PolicyFileTest, MissingAndForeignFilesAreNamed) {
  EXPECT_THAT(ReadError("/nonexistent/p.pt"), HasSubstr("'/nonexistent/p.pt': no such file"));
  const fs::path p = fs::temp_directory_path() / ("tihdp_pf_tensor_" + std::to_string(::getpid()));
  torch::serialize::OutputArchive a;
  a.write("weights", torch::zeros({2}));
  a.save_to(p.string());
  EXPECT_THAT(ReadError(p.string()), HasSubstr("no 'format' entry"));
  fs::remove(p);
}

// A policy whose weights are not finite is refused when it is read, naming the file, the actor
// and the tensor; its description alone still reads (ReadPolicyInfo does not load the actors).
TEST(PolicyFileTest, NonFiniteWeightsAreRefusedNamingTheTensor) {
  const PolicyInfo info = SmallInfo();
  nets::PolicyNetworks n = nets::BuildActors(info);
  {
    torch::NoGradGuard no_grad;
    n.hi->head->weight.view({-1})[3] = std::numeric_limits<float>::quiet_NaN();
    n.hi->head->weight.view({-1})[5] = std::numeric_limits<float>::quiet_NaN();
  }
  const std::string nan_hi = Write("nan_hi", info, n);
  const std::string err = ReadError(nan_hi);
  EXPECT_THAT(err, HasSubstr("policy file '" + nan_hi + "': actor_hi parameter head.weight "
                             "holds 2 NaN of its " +
                             std::to_string(n.hi->head->weight.numel()) + " values"));
  EXPECT_EQ(ReadPolicyInfo(nan_hi).higher_obs, info.higher_obs);
  try {
    LoadPolicy(nan_hi);
    ADD_FAILURE() << "LoadPolicy accepted NaN weights";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("actor_hi parameter head.weight holds 2 NaN"));
  }

  nets::PolicyNetworks m = nets::BuildActors(info);
  {
    torch::NoGradGuard no_grad;
    m.lo->base->input_norm->bias.view({-1})[0] = -std::numeric_limits<float>::infinity();
  }
  const std::string inf_lo = Write("inf_lo", info, m);
  EXPECT_THAT(ReadError(inf_lo), HasSubstr("policy file '" + inf_lo + "': actor_lo parameter "
                                           "base.input_norm.bias holds 1 infinite of its"));
  fs::remove(nan_hi);
  fs::remove(inf_lo);
}

// A loaded policy keeps its weights: teams are built from it after the file is gone.
TEST(PolicyFileTest, LoadedPolicyOutlivesItsFile) {
  const PolicyInfo info = SmallInfo();
  const std::string p = Write("loaded", info, nets::BuildActors(info));
  const std::shared_ptr<const LoadedPolicy> loaded = LoadPolicy(p);
  fs::remove(p);
  EXPECT_EQ(loaded->file(), p);
  EXPECT_EQ(loaded->info().higher_obs, info.higher_obs);
  const nets::PolicyNetworks* n = nets::NetworksOf(*loaded);
  ASSERT_NE(n, nullptr);
  const nets::PolicyNetworks copy = nets::CopyActors(loaded->info(), *n);
  EXPECT_TRUE(torch::equal(copy.hi->head->weight, (*n).hi->head->weight));
  EXPECT_NE(copy.hi->head->weight.data_ptr(), (*n).hi->head->weight.data_ptr());
}

}  // namespace
}  // namespace policy
