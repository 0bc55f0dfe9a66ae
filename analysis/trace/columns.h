#pragma once
// The columns of the per-robot and per-object frame arrays of a rollout step record, in file
// order: the one table that the reader, the writer, the comparer (SameRolloutData) and the
// format document (analysis/trace/format.md, checked by a test) follow. Adding a column here adds
// it everywhere; it is a format change (bump kRolloutFormatVersion, see the format's
// Versioning section).

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "analysis/trace/rollout.h"

namespace analysis::trace {

enum class ColumnKind {
  kReal,  ///< A double (JSON number, or "nan", "inf", "-inf").
  kInt,   ///< An int (JSON integer).
  kFlag,  ///< A bool written as the integer 0 or 1.
};

/// One column of a frame array; exactly one of the member pointers is set, as `kind` says.
template <typename Frame>
struct FrameColumn {
  std::string_view name;
  ColumnKind kind = ColumnKind::kReal;
  double Frame::*real = nullptr;
  int Frame::*integer = nullptr;
  bool Frame::*flag = nullptr;
};

inline constexpr FrameColumn<RobotFrame> kRobotColumns[] = {
    {.name = "x", .real = &RobotFrame::x},
    {.name = "y", .real = &RobotFrame::y},
    {.name = "theta", .real = &RobotFrame::theta},
    {.name = "vx", .real = &RobotFrame::vx},
    {.name = "vy", .real = &RobotFrame::vy},
    {.name = "omega", .real = &RobotFrame::omega},
    {.name = "cmd_v", .real = &RobotFrame::cmd_v},
    {.name = "cmd_omega", .real = &RobotFrame::cmd_omega},
    {.name = "cmd_discrete", .kind = ColumnKind::kInt, .integer = &RobotFrame::cmd_discrete},
};

inline constexpr FrameColumn<ObjectFrame> kObjectColumns[] = {
    {.name = "x", .real = &ObjectFrame::x},
    {.name = "y", .real = &ObjectFrame::y},
    {.name = "theta", .real = &ObjectFrame::theta},
    {.name = "vx", .real = &ObjectFrame::vx},
    {.name = "vy", .real = &ObjectFrame::vy},
    {.name = "omega", .real = &ObjectFrame::omega},
    {.name = "delivered", .kind = ColumnKind::kFlag, .flag = &ObjectFrame::delivered},
    {.name = "reward", .real = &ObjectFrame::reward},
};

/// "[x, y, theta, ...]": the column names as the format document and error messages show them.
template <typename Frame>
std::string ColumnLayout(std::span<const FrameColumn<Frame>> columns) {
  std::string s = "[";
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (k > 0) s += ", ";
    s += columns[k].name;
  }
  return s + "]";
}

}  // namespace analysis::trace
