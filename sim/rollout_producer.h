#pragma once
// Where results come from: the build (version, commit, build type) and the machine (CPU model),
// recorded in rollout headers, results.json and reports.

#include <string>

#include "sim/rollout.h"

namespace sim {

/// This program as a rollout producer: tool "tihdp <version>", the commit (`git describe
/// --always --dirty` at build time, "unknown" outside a git checkout), the CMake build type and
/// the CPU model.
RolloutProducer ThisProducer();

/// The CPU model from /proc/cpuinfo ("model name"), or "unknown".
std::string CpuModel();

}  // namespace sim
