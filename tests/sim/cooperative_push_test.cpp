// Cooperative pushing is not a collision (issue 21): two robots that push one medium object
// side by side at the default robot clearance (sim::kSafetyClearanceM, 5 cm, plus the shield's
// 1 cm) push about 38 degrees off the push direction each, which still gives 2 x 10 N x cos 38
// = 15.8 N against the 13.7 N of the medium object's stiction; so do two at the scripted teams'
// spacing, 2 cm more. Checked in the simulator: the
// object moves, the robots keep their clearance.

#include <gtest/gtest.h>

#include <cmath>

#include "sim/tolerances.h"
#include "tests/sim/sim_fixtures.h"

namespace sim {
namespace {

using model::WeightClass;
using testing::MakeConfig;
using testing::MakeModel;

struct Push {
  double moved_m = 0;          ///< How far the object moved along +x.
  double min_clearance_m = 1;  ///< Smallest robot-robot gap.
};

// Robots at lateral +-offset behind the object (touching it), heading +x, driving forward.
Push PushTogether(double lateral_offset_m, int steps) {
  const model::Model m = MakeModel(2, 0, 1, 0, steps + 1);
  const double touch = m.robot_radius_m + m.object_radius_m;
  const double back = std::sqrt(touch * touch - lateral_offset_m * lateral_offset_m);
  const Configuration c = MakeConfig(
      m, {{-back, lateral_offset_m, 0}, {-back, -lateral_offset_m, 0}}, {{0.0, 0.0, 3.5, 0.0}},
      {WeightClass::kMedium});
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, c);
  Actions a(s);
  a.SetContinuous(0, 0, m.max_speed_mps, 0);
  a.SetContinuous(0, 1, m.max_speed_mps, 0);
  Push p;
  for (int t = 0; t < steps; ++t) {
    Step(m, s, a, nullptr, {.auto_reset = false});
    const double gap = std::hypot(s.robot_x(0, 0) - s.robot_x(0, 1), s.robot_y(0, 0) - s.robot_y(0, 1)) -
                       2 * m.robot_radius_m;
    p.min_clearance_m = std::min(p.min_clearance_m, gap);
  }
  p.moved_m = s.object_x(0, 0);
  return p;
}

TEST(CooperativePushTest, TwoRobotsPushAMediumObjectSideBySideAtTheSafetyClearance) {
  const model::Model m = MakeModel(2, 0, 1, 0, 40);
  // The shield's robot clearance (6 cm), and the scripted teams' spacing (policy::CoPushSpacing:
  // 2 cm more, about 41 degrees off the push direction: 2 x 10 N x cos 41 = 15.1 N).
  for (const double clearance : {kSafetyClearanceM + 0.01, kSafetyClearanceM + 0.03}) {
    SCOPED_TRACE(clearance);
    const double offset = m.robot_radius_m + clearance / 2;
    const Push p = PushTogether(offset, 30);  // 3 s
    EXPECT_GT(p.moved_m, 0.6);  // it moves, at nearly full speed (0.78 m in 3 s at 6 cm)
    EXPECT_GE(p.min_clearance_m, kSafetyClearanceM);
  }
  // One robot alone cannot: 10 N against 13.7 N.
  const model::Model one = MakeModel(1, 0, 1, 0, 40);
  BatchState s(one, {.num_envs = 1, .seed = 1});
  const double touch = one.robot_radius_m + one.object_radius_m;
  SetConfiguration(one, s, 0, MakeConfig(one, {{-touch, 0, 0}}, {{0.0, 0.0, 3.5, 0.0}}, {WeightClass::kMedium}));
  Actions a(s);
  a.SetContinuous(0, 0, one.max_speed_mps, 0);
  for (int t = 0; t < 30; ++t) Step(one, s, a, nullptr, {.auto_reset = false});
  EXPECT_LT(s.object_x(0, 0), 0.01);
}

}  // namespace
}  // namespace sim
