// Test tool: copies a policy file with one weight replaced, for the CLI tests of non-finite
// weights (tests/apps/policy_cli_test.cpp). Usage: poison_policy IN OUT actor_hi|actor_lo nan|inf
// The first element of the actor's first parameter becomes NaN or +inf.
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "policy/learned/torch_backend/nets.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: poison_policy IN OUT actor_hi|actor_lo nan|inf\n");
    return 2;
  }
  policy::PolicyInfo info;
  policy::nets::PolicyNetworks n = policy::nets::ReadPolicy(argv[1], info);
  const bool hi = std::strcmp(argv[3], "actor_hi") == 0;
  const float value = std::strcmp(argv[4], "nan") == 0 ? std::numeric_limits<float>::quiet_NaN()
                                                       : std::numeric_limits<float>::infinity();
  {
    torch::NoGradGuard no_grad;
    torch::Tensor p = (hi ? n.hi : n.lo)->parameters().front();
    p.view({-1})[0] = value;
  }
  torch::serialize::OutputArchive a;
  policy::nets::WritePolicy(a, info, n);
  policy::nets::SaveArchiveAtomically(a, argv[2]);
  return 0;
}
