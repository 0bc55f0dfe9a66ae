// The one definition of COR and TOCR per episode (sim/transport.h).

#include "sim/transport.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace sim {
namespace {

using ::testing::HasSubstr;
using model::WeightClass;

TEST(TransportTest, OnlyTransportableObjectsCountAndCompleteMeansAllOfThem) {
  // Three robots: light (1 needed) and medium (2) are transportable, heavy (8) is not.
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1);
  const std::vector<WeightClass> classes = {WeightClass::kLight, WeightClass::kHeavy,
                                            WeightClass::kMedium, WeightClass::kLight};
  TransportCount c = CountTransport(m, classes, std::vector<unsigned char>{1, 1, 0, 1});
  EXPECT_EQ(c.transportable, 3);
  EXPECT_EQ(c.delivered, 2);  // the delivered heavy one does not count
  EXPECT_DOUBLE_EQ(EpisodeCor(c), 2.0 / 3.0);
  EXPECT_FALSE(c.complete());
  c = CountTransport(m, classes, std::vector<unsigned char>{1, 0, 1, 1});
  EXPECT_DOUBLE_EQ(EpisodeCor(c), 1.0);
  EXPECT_TRUE(c.complete());
  // Nothing transportable: nothing was transported, so no episode is complete (TOCR 0).
  EXPECT_FALSE((TransportCount{.transportable = 0, .delivered = 0}.complete()));
  EXPECT_THAT([&] { CountTransport(m, classes, std::vector<unsigned char>{1}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("4 classes but 1 delivered flags")));
}

TEST(TransportTest, AStateCountsAsItsRecordWould) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1);
  BatchState s(m, {.num_envs = 2, .seed = 4});
  ResetAll(m, s);
  const TransportCount c = CountTransport(m, s, 1);
  EXPECT_EQ(c.transportable, m.num_transportable);
  EXPECT_EQ(c.transportable, 3);
  EXPECT_EQ(c.delivered, 0);
}

// No transportable object: COR is 0/0, refused rather than scored 0 (the trainer used to log 0
// where evaluation threw).
TEST(TransportTest, AScenarioWithoutATransportableObjectHasNoCor) {
  const model::Model heavy_only = tihdp_testing::MakeModel(3, 0, 0, 2);
  EXPECT_EQ(heavy_only.num_transportable, 0);
  EXPECT_THAT(NoCorReason(heavy_only), HasSubstr("has no transportable object"));
  EXPECT_THAT([] { EpisodeCor({}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("COR is undefined")));
  EXPECT_EQ(NoCorReason(tihdp_testing::MakeModel(3, 1, 0, 2)), "");
}

}  // namespace
}  // namespace sim
