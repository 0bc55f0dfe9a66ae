#pragma once
// What a team may report about one robot's decision besides its command (TeamPolicy::
// GetInternals): TIHDP's priority layer and signals, recorded in rollouts and read by the
// monitors. Plain data, no torch.

#include <vector>

namespace policy {

/// Per-robot policy internals; an empty vector or -1 means "the policy does not have it".
struct RobotInternals {
  std::vector<double> priority;  ///< phi_i, size M, or empty.
  int target = -1;               ///< l*_i, the object the robot works on; -1 = none.
  int alpha = -1;                ///< Request signal alpha_i in {0,1}; -1 = n/a.
  int beta = -1;                 ///< Response signal beta_i in {0,1}; -1 = n/a.
  std::vector<int> c;            ///< Priority commands c_i in {-1,1}^K, or empty.
};

}  // namespace policy
