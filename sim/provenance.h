#pragma once
// Where results come from: the build (version, commit, build type) and the machine (CPU model),
// recorded in rollout headers, training runs, results.json and reports.

#include <string>

namespace sim {

/// What produced a result. All empty when unknown (a version 1 rollout); a converter from
/// another tool fills `tool` with its own name.
struct Provenance {
  std::string tool;        ///< E.g. "tihdp 0.1.0".
  std::string commit;      ///< `git describe` of the build, or "unknown".
  std::string build_type;  ///< CMake build type ("Release", ...).
  std::string cpu;         ///< CPU model (/proc/cpuinfo), or "unknown".
};

/// This program: tool "tihdp <version>", the commit (`git describe --always --dirty` at build
/// time, "unknown" outside a git checkout), the CMake build type and the CPU model.
Provenance ThisBuild();

/// The CPU model from /proc/cpuinfo ("model name"), or "unknown".
std::string CpuModel();

}  // namespace sim
