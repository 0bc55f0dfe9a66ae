// sim_other_lanes: the lane-comparison run (tests/sim/lane_run.h) built against a copy of the
// simulator with the other block width (8 <-> 16 lanes); lanes_test.cpp compares its output
// with the same run in the main build. Prints "lanes N", then one line per env.

#include <iostream>

#include "tests/sim/lane_run.h"

int main() {
  std::cout << "lanes " << sim::kLanes << '\n';
  for (const sim::testing::LaneCase& c : sim::testing::LaneCases()) {
    std::cout << sim::testing::RunLaneCase(c);
  }
  return 0;
}
