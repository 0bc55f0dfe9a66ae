// The rollout column table (analysis/trace/columns.h) against the format document.

#include "analysis/trace/columns.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "analysis/trace/jsonl.h"

namespace analysis::trace {
namespace {

using ::testing::HasSubstr;

// The row of the format document's step table for `field`: "| `robots` | N arrays of 9 | `[...]`".
std::string DocRow(const std::string& field) {
  std::ifstream in(std::string(TIHDP_SOURCE_DIR) + "/analysis/trace/format.md");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `" + field + "` |", 0) == 0) return line;
  }
  ADD_FAILURE() << "rollout_format.md has no row for " << field;
  return {};
}

template <typename Frame, std::size_t K>
void ExpectDocumented(const std::string& field, const std::string& count,
                      const FrameColumn<Frame> (&columns)[K]) {
  const std::string row = DocRow(field);
  EXPECT_THAT(row, HasSubstr(count + " arrays of " + std::to_string(K) + " |")) << row;
  const std::size_t open = row.find("`[");
  ASSERT_NE(open, std::string::npos) << row;
  const std::size_t close = row.find("]`", open);
  ASSERT_NE(close, std::string::npos) << row;
  EXPECT_EQ(row.substr(open + 1, close - open), ColumnLayout<Frame>(columns));
}

TEST(RolloutColumnsTest, FormatDocumentListsExactlyTheTableColumns) {
  ExpectDocumented("robots", "N", kRobotColumns);
  ExpectDocumented("objects", "M", kObjectColumns);
}

// The example at the end of the format document is a valid rollout as described there.
TEST(RolloutColumnsTest, FormatDocumentExampleReads) {
  std::ifstream in(std::string(TIHDP_SOURCE_DIR) + "/analysis/trace/format.md");
  std::string line, example;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      if (inside) break;
      inside = true;
      continue;
    }
    if (inside) example += line + "\n";
  }
  std::istringstream text(example);
  const Rollout r = ReadRollout(text, "rollout_format.md");
  EXPECT_EQ(r.header.version, 2);
  ASSERT_TRUE(r.header.team_priority.layer);
  EXPECT_EQ(r.header.team.priority.communication, false);
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_TRUE(r.episodes[0].complete);
  EXPECT_FALSE(r.episodes[1].complete);
}

TEST(RolloutColumnsTest, EveryColumnHasTheMemberItsKindNames) {
  auto check = [](const auto& columns) {
    for (const auto& c : columns) {
      const int set = (c.real != nullptr) + (c.integer != nullptr) + (c.flag != nullptr);
      EXPECT_EQ(set, 1) << c.name;
      EXPECT_EQ(c.kind == ColumnKind::kReal, c.real != nullptr) << c.name;
      EXPECT_EQ(c.kind == ColumnKind::kInt, c.integer != nullptr) << c.name;
      EXPECT_EQ(c.kind == ColumnKind::kFlag, c.flag != nullptr) << c.name;
    }
  };
  check(kRobotColumns);
  check(kObjectColumns);
}

}  // namespace
}  // namespace analysis::trace
