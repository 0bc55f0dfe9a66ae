#pragma once
// Runs the `tihdp` program (TIHDP_BINARY, set by tests/CMakeLists.txt) for end-to-end tests.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace tihdp_testing {

struct Result {
  int exit_code;
  std::string output;  ///< stdout and stderr together
};

/// The program under test: TIHDP_BINARY, or $TIHDP_TEST_BINARY if set (to run these tests
/// against another build, e.g. an older commit, and see which of them fail there).
inline std::string TihdpBinary() {
  const char* other = std::getenv("TIHDP_TEST_BINARY");
  return other != nullptr && *other != '\0' ? other : TIHDP_BINARY;
}

/// Runs `tihdp ARGS` through the shell and returns its exit code and output.
inline Result RunTihdp(const std::string& args) {
  const std::string cmd = TihdpBinary() + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// The JSON document in `path` (throws nlohmann's parse error if it is not one).
inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// A fresh, empty directory under the test temp dir.
/// A new empty folder for one test process: ctest runs the tests of one suite in parallel
/// processes, so the name carries the process id (a suite's shared fixture files, e.g. the
/// policies PolicyCliTest trains once, must not be rewritten under another process).
inline std::string FreshDir(const std::string& name) {
  const std::string d =
      ::testing::TempDir() + "/tihdp_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace tihdp_testing
