#include "analysis/optimality/plan.h"

#include <gtest/gtest.h>

namespace analysis::optimality {
namespace {
TEST(PlanTest, Placeholder) {}
}  // namespace
}  // namespace analysis::optimality
