#include "analysis/optimality/team_sizes.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

namespace analysis::optimality {
namespace {

TEST(TeamSizesTest, Smoke) {
  ArrangementParams p;
  for (int k = 1; k <= 6; ++k) {
    const ContactArrangement a = BestArrangement(p, k);
    std::printf("k=%d kmax=%d feas=%d G=%.6f L=%.2e status=%d %s\n", k, a.k_max, a.feasible,
                a.goal_force_n, a.lateral_force_n, a.ipopt_status, a.ipopt_message.c_str());
    for (std::size_t j = 0; j < a.force_n.size(); ++j)
      std::printf("   t=%.5f f=%.6f\n", a.contact_angle_rad[j], a.force_n[j]);
  }
}

}  // namespace
}  // namespace analysis::optimality
