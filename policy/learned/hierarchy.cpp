#include "policy/learned/hierarchy.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace policy {

int HigherOutputs(Method method, const ObsConfig& obs, int num_objects) {
  switch (method) {
    case Method::kTihdp:
    case Method::kTihdpNoCom: return obs.k_objects + 2;
    case Method::kLocal: return obs.k_objects;
    case Method::kGlobal: return num_objects;
  }
  return 0;
}

bool HigherIsBernoulli(Method method) {
  return method == Method::kTihdp || method == Method::kTihdpNoCom;
}

int HigherObsSize(Method method, const ObsConfig& obs, int num_robots, int num_objects) {
  return method == Method::kGlobal ? HigherGlobalObsSize(num_robots, num_objects)
                                   : HigherLocalObsSize(obs);
}

int HigherActionWidth(Method method, const ObsConfig& obs) {
  return HigherIsBernoulli(method) ? obs.k_objects + 2 : 1;
}

Hierarchy::Hierarchy(Method method, const ObsConfig& obs, const PriorityConfig& priority,
                     int num_envs, int num_robots, int num_objects)
    : method_(method),
      obs_(obs),
      num_envs_(num_envs),
      num_robots_(num_robots),
      num_objects_(num_objects) {
  ValidateObsConfig(obs);
  if (num_envs < 1 || num_robots < 1 || num_objects < 1) {
    throw std::invalid_argument("Hierarchy: needs >= 1 environment, robot and object (got " +
                                std::to_string(num_envs) + ", " + std::to_string(num_robots) +
                                ", " + std::to_string(num_objects) + ")");
  }
  if (priority.variant != PriorityVariant::kProjected) {
    throw std::invalid_argument(
        "learned policies run the projected priority variant only (the paper variant can make "
        "priorities NaN, which no network was trained on)");
  }
  if (!(priority.k_phi > 0 && priority.k_phi < 1)) {
    throw std::invalid_argument("k_phi = " + std::to_string(priority.k_phi) + ": must lie in (0, 1)");
  }
  priority_ = priority;
  priority_.communication = priority.communication && method == Method::kTihdp;
  const std::size_t rows = static_cast<std::size_t>(num_envs) * num_robots;
  phi_.assign(rows * num_objects, 0.0);
  target_.assign(rows, -1);
  alpha_.assign(rows, 0);
  beta_.assign(rows, 0);
  ids_.assign(rows * obs.k_objects, -1);
  c_.assign(rows * obs.k_objects, 0);
  in_.num_robots = num_robots;
  in_.num_objects = num_objects;
}

void Hierarchy::Reset(const sim::BatchState& state, std::span<const int> envs) {
  std::vector<unsigned char> delivered(num_objects_);
  const int K = obs_.k_objects;
  for (int e : envs) {
    for (int l = 0; l < num_objects_; ++l) delivered[l] = state.delivered(e, l);
    const PriorityOutput init = InitialPriorities(num_robots_, delivered);
    for (int i = 0; i < num_robots_; ++i) {
      const std::size_t r = Row(e, i);
      std::copy_n(&init.phi[static_cast<std::size_t>(i) * num_objects_], num_objects_,
                  &phi_[r * num_objects_]);
      // TIHDP starts from the priority layer's target; the two-layered methods have none
      // until their first higher action.
      target_[r] = HigherIsBernoulli(method_) ? init.target[i] : -1;
      alpha_[r] = beta_[r] = 0;
      std::fill_n(&ids_[r * K], K, -1);
      std::fill_n(&c_[r * K], K, 0);
    }
  }
}

void Hierarchy::BuildHigher(const model::Model& model, const sim::BatchState& state,
                            std::span<float> obs, std::span<float> mask) {
  const int osz = HigherObsSize(method_, obs_, num_robots_, num_objects_);
  const int A = HigherOutputs(method_, obs_, num_objects_);
  const std::size_t rows = static_cast<std::size_t>(state.num_envs()) * num_robots_;
  if (state.num_envs() > num_envs_ || obs.size() < rows * osz || mask.size() < rows * A) {
    throw std::logic_error("Hierarchy::BuildHigher: buffers or batch of the wrong size");
  }
  const int K = obs_.k_objects;
  for (int e = 0; e < state.num_envs(); ++e) {
    for (int i = 0; i < num_robots_; ++i) {
      const std::size_t r = Row(e, i);
      std::span<float> row = obs.subspan(r * osz, osz);
      std::span<float> m = mask.subspan(r * A, A);
      if (method_ == Method::kGlobal) {
        BuildHigherGlobalObs(model, state, obs_, e, i, row);
        bool any = false;
        for (int l = 0; l < num_objects_; ++l) {
          m[l] = state.delivered(e, l) ? 0.0f : 1.0f;
          any = any || m[l] > 0;
        }
        if (!any) m[0] = 1.0f;
        continue;
      }
      std::span<int> ids(&ids_[r * K], K);
      BuildHigherLocalObs(model, state, obs_, e, i, row, ids);
      for (int k = 0; k < K; ++k) m[k] = ids[k] >= 0 ? 1.0f : 0.0f;
      if (HigherIsBernoulli(method_)) {
        const float com = priority_.communication ? 1.0f : 0.0f;
        m[K] = m[K + 1] = com;
      } else if (ids[0] < 0) {
        m[0] = 1.0f;
      }
    }
  }
}

void Hierarchy::Apply(const sim::BatchState& state, std::span<const int> actions) {
  const int K = obs_.k_objects;
  const int W = HigherActionWidth(method_, obs_);
  const int N = num_robots_, M = num_objects_;
  if (actions.size() < static_cast<std::size_t>(state.num_envs()) * N * W) {
    throw std::logic_error("Hierarchy::Apply: action buffer too small");
  }
  for (int e = 0; e < state.num_envs(); ++e) {
    if (!HigherIsBernoulli(method_)) {
      for (int i = 0; i < N; ++i) {
        const std::size_t r = Row(e, i);
        const int a = actions[r];
        int t = -1;
        if (method_ == Method::kLocal) {
          if (a < 0 || a >= K) throw std::logic_error("Hierarchy::Apply: local index out of range");
          t = ids_[r * K + a];
        } else {
          if (a < 0 || a >= M) throw std::logic_error("Hierarchy::Apply: object id out of range");
          t = state.delivered(e, a) ? -1 : a;
        }
        target_[r] = t;
      }
      continue;
    }
    in_.phi.assign(&phi_[Row(e, 0) * M], &phi_[Row(e, 0) * M] + static_cast<std::size_t>(N) * M);
    in_.target.assign(&target_[Row(e, 0)], &target_[Row(e, 0)] + N);
    in_.cbar.assign(static_cast<std::size_t>(N) * M, 0);
    in_.alpha.assign(N, 0);
    in_.beta.assign(N, 0);
    in_.delivered.assign(M, 0);
    for (int l = 0; l < M; ++l) in_.delivered[l] = state.delivered(e, l);
    for (int i = 0; i < N; ++i) {
      const std::size_t r = Row(e, i);
      const int* a = &actions[r * W];
      for (int k = 0; k < K; ++k) {
        c_[r * K + k] = a[k] ? 1 : -1;
        const int id = ids_[r * K + k];
        if (id >= 0) in_.cbar[static_cast<std::size_t>(i) * M + id] = c_[r * K + k];
      }
      const bool com = priority_.communication;
      alpha_[r] = com && a[K] ? 1 : 0;
      beta_[r] = com && a[K + 1] ? 1 : 0;
      in_.alpha[i] = alpha_[r];
      in_.beta[i] = beta_[r];
    }
    const PriorityOutput out = UpdatePriorities(priority_, in_);
    std::copy(out.phi.begin(), out.phi.end(), &phi_[Row(e, 0) * M]);
    for (int i = 0; i < N; ++i) target_[Row(e, i)] = out.target[i];
  }
}

void Hierarchy::BuildLower(const model::Model& model, const sim::BatchState& state,
                           std::span<float> obs) {
  const int osz = LowerObsSize();
  const std::size_t rows = static_cast<std::size_t>(state.num_envs()) * num_robots_;
  if (obs.size() < rows * osz) throw std::logic_error("Hierarchy::BuildLower: buffer too small");
  for (int e = 0; e < state.num_envs(); ++e) {
    for (int i = 0; i < num_robots_; ++i) {
      const std::size_t r = Row(e, i);
      BuildLowerObs(model, state, obs_, e, i, target_[r], obs.subspan(r * osz, osz));
    }
  }
}

std::vector<int> Hierarchy::commands(int env, int robot) const {
  if (!HigherIsBernoulli(method_)) return {};
  const std::size_t r = Row(env, robot);
  const int K = obs_.k_objects;
  return std::vector<int>(c_.begin() + r * K, c_.begin() + (r + 1) * K);
}

}  // namespace policy
