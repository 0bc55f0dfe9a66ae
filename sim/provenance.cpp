#include "sim/provenance.h"

#include <fstream>

#include "tihdp_build_info.h"

namespace sim {

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    const auto begin = line.find_first_not_of(" \t", colon + 1);
    if (begin == std::string::npos) break;
    return line.substr(begin);
  }
  return "unknown";
}

Provenance ThisBuild() {
  Provenance p;
  p.tool = std::string("tihdp ") + TIHDP_VERSION;
  p.commit = TIHDP_GIT_DESCRIBE;
  p.build_type = TIHDP_BUILD_TYPE;
  p.cpu = CpuModel();
  return p;
}

}  // namespace sim
