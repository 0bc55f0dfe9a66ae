// The shield's invariance argument in Z3 (analysis/proofs/shield_proofs.h): the distance lemma
// and the pair and wall invariance are proved; the seeded fault (each robot of a pair taking the
// whole budget) is refuted with a counterexample.

#include "analysis/proofs/shield_proofs.h"

#include <gtest/gtest.h>

namespace analysis {
namespace {

TEST(ShieldProofsTest, TheInvarianceArgumentIsProvedAndItsFaultRefuted) {
  for (ShieldProperty p : {ShieldProperty::kDistanceLemma, ShieldProperty::kPairInvariance,
                           ShieldProperty::kWallInvariance}) {
    const ShieldProofResult r = ProveShieldProperty(p);
    EXPECT_TRUE(r.proved) << ToString(p) << (r.counterexample ? ": counterexample " + r.model : ": unknown");
  }
  const ShieldProofResult fault = ProveShieldProperty(ShieldProperty::kFullBudgetPairs);
  EXPECT_FALSE(fault.proved);
  EXPECT_TRUE(fault.counterexample) << "Z3 did not find the counterexample";
}

}  // namespace
}  // namespace analysis
