// Names of the report's enums, and what makes a report clean.
#include "analysis/collisions/audit.h"

#include <stdexcept>


namespace analysis::collisions {

const char* ToString(EventKind k) {
  switch (k) {
    case EventKind::kRobotRobot: return "robot-robot contact";
    case EventKind::kRobotObject: return "robot-object contact (not its target)";
    case EventKind::kObjectObject: return "object-object contact";
    case EventKind::kWall: return "wall contact";
    case EventKind::kOutsideArena: return "outside the arena";
    case EventKind::kPenetration: return "penetration beyond tolerance";
    case EventKind::kTunnelling: return "contact between frames (tunnelling)";
    case EventKind::kNearMiss: return "near miss";
  }
  return "?";
}

const char* ToString(Severity s) {
  switch (s) {
    case Severity::kInfo: return "info";
    case Severity::kWarning: return "warning";
    case Severity::kCritical: return "critical";
  }
  return "?";
}

const char* ToString(PairClass c) {
  switch (c) {
    case PairClass::kRobotRobot: return "robot-robot";
    case PairClass::kRobotObject: return "robot-object";
    case PairClass::kObjectObject: return "object-object";
    case PairClass::kRobotWall: return "robot-wall";
    case PairClass::kObjectWall: return "object-wall";
  }
  return "?";
}

bool CollisionReport::clean() const {
  return summary.by_severity[static_cast<int>(Severity::kWarning)] == 0 &&
         summary.by_severity[static_cast<int>(Severity::kCritical)] == 0 &&
         cross_check.over_tolerance == 0 && fcl_errors.empty() && error.empty() &&
         summary.frames > 0;
}

}  // namespace analysis::collisions
