// The text and JSON forms of a proof report (reports/proof_report.h), on a real small run.

#include "reports/proof_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace analysis {
namespace {

using ::testing::HasSubstr;
using policy::PriorityVariant;

ProofOptions SmallOptions(std::vector<PriorityVariant> variants, int max_objects, int max_robots) {
  ProofOptions o;
  o.max_objects = max_objects;
  o.max_robots = max_robots;
  o.variants = std::move(variants);
  o.timeout_ms = 60000;  // Generous: a loaded CI machine must not turn a proof into "unknown".
  return o;
}

TEST(ProofReportTest, JsonParsesAndCarriesTheCounterexample) {
  ProofOptions o = SmallOptions({PriorityVariant::kProjected, PriorityVariant::kPaper}, 2, 1);
  const ProofReport report = ProvePriorityInvariants(o);
  const nlohmann::json j = nlohmann::json::parse(reports::FormatProofReportJson(report));
  EXPECT_TRUE(j.at("expected_state").get<bool>());
  EXPECT_EQ(j.at("options").at("max_objects").get<int>(), 2);
  EXPECT_FALSE(j.at("z3_version").get<std::string>().empty());
  const nlohmann::json& results = j.at("results");
  ASSERT_EQ(results.size(), report.results.size());
  int counterexamples = 0;
  for (const nlohmann::json& r : results) {
    const std::string outcome = r.at("outcome").get<std::string>();
    if (r.at("variant") == "projected") {
      EXPECT_EQ(outcome, "proved");
      continue;
    }
    {
      EXPECT_EQ(outcome, "counterexample");
      const nlohmann::json& c = r.at("counterexample");
      EXPECT_TRUE(c.at("confirmed").get<bool>());
      const int n = c.at("input").at("num_robots").get<int>();
      const int m = c.at("input").at("num_objects").get<int>();
      EXPECT_EQ(c.at("input").at("phi").size(), static_cast<std::size_t>(n * m));
      EXPECT_EQ(c.at("output").at("phi").size(), static_cast<std::size_t>(n * m));
      for (const nlohmann::json& x : c.at("output").at("phi")) {
        // Finite values are numbers; NaN and infinities are written as strings.
        EXPECT_TRUE(x.is_number() || x == "nan" || x == "inf" || x == "-inf") << x;
      }
      ++counterexamples;
    }
  }
  EXPECT_EQ(counterexamples, 2 * 3);
}

TEST(ProofReportTest, TextReportShowsTableCounterexampleAndVerdict) {
  const ProofReport report = ProvePriorityInvariants(
      SmallOptions({PriorityVariant::kProjected, PriorityVariant::kPaper}, 2, 1));
  const std::string text = reports::FormatProofReportText(report);
  EXPECT_THAT(text, HasSubstr("solver ms"));
  EXPECT_THAT(text, HasSubstr("projected  I1"));
  EXPECT_THAT(text, HasSubstr("C++ replay, policy::UpdatePriorities(paper)"));
  EXPECT_THAT(text, HasSubstr("Expected state (projected proved, paper refuted with a confirmed "
                              "replay): yes"));
}

}  // namespace
}  // namespace analysis
