#include "policy/learned/imitation.h"

#include <stdexcept>
#include <string>

namespace policy {

namespace {

PriorityConfig TeacherPriority(Method method, double k_phi) {
  if (!HigherIsBernoulli(method)) {
    throw std::invalid_argument(
        "imitation: the scripted prioritized team acts in the TIHDP action space only "
        "(method tihdp or tihdp-nocom), not in method " + std::string(ToString(method)) + "'s");
  }
  return {.variant = PriorityVariant::kProjected,
          .k_phi = k_phi,
          .communication = method == Method::kTihdp};
}

}  // namespace

Teacher::Teacher(const model::Model& model, Method method, double k_phi,
                 const sim::BatchState& state)
    : team_(model, state.num_envs(), TeacherPriority(method, k_phi)), unused_(state) {}

void Teacher::Reset(const model::Model& model, const sim::BatchState& state,
                    std::span<const int> envs) {
  team_.OnEpisodeStart(model, state, envs);
}

void Teacher::Act(const model::Model& model, const sim::BatchState& state, const Hierarchy& hier,
                  std::span<int> higher) {
  const int E = state.num_envs(), N = hier.num_robots();
  const int K = static_cast<int>(hier.slots(0, 0).size());
  const std::size_t rows = static_cast<std::size_t>(E) * N;
  if (higher.size() < rows * (K + 2) || N != state.num_robots()) {
    throw std::logic_error("Teacher::Act: buffers or hierarchy of the wrong size");
  }
  team_.Act(model, state, unused_);
  for (int e = 0; e < E; ++e) {
    for (int i = 0; i < N; ++i) {
      const std::size_t r = static_cast<std::size_t>(e) * N + i;
      const std::span<const int> by_id = team_.CommandsById(e, i);
      const std::span<const int> ids = hier.slots(e, i);
      int* h = &higher[r * (K + 2)];
      for (int k = 0; k < K; ++k) h[k] = ids[k] >= 0 && by_id[ids[k]] > 0 ? 1 : 0;
      team_.GetInternals(e, i, internals_);
      h[K] = internals_.alpha > 0 ? 1 : 0;
      h[K + 1] = internals_.beta > 0 ? 1 : 0;
    }
  }
}

}  // namespace policy
