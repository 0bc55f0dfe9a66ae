// Names of the report's enums, and the two entry points: a fresh run and a rollout file.
#include "analysis/collisions/audit.h"

#include <stdexcept>

#include "model/spec_yaml.h"
#include "sim/rollout_io.h"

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
         cross_check.over_tolerance == 0 && fcl_errors.empty();
}

CollisionReport AnalyzeTeam(const model::Model& model, const policy::TeamSpec& team, RunOptions options,
                            const CollisionOptions& collision_options) {
  CollisionAuditor auditor(model, collision_options);
  RunObserved(model, team, std::move(options), auditor);
  CollisionReport report = auditor.Finish();
  report.team = policy::Describe(team);
  report.source = "fresh run";
  return report;
}

CollisionReport AnalyzeRolloutFile(const std::string& path, const CollisionOptions& options) {
  const sim::Rollout rollout = sim::ReadRolloutFile(path);
  const model::Model model = CompileRolloutScenario(rollout, path);
  CollisionAuditor auditor(model, options);
  FeedRollout(rollout, auditor);
  CollisionReport report = auditor.Finish();
  report.team = rollout.header.team.name;
  report.source = path;
  for (const std::string& wmsg : rollout.warnings) report.warnings.push_back(wmsg);
  return report;
}

}  // namespace analysis::collisions
