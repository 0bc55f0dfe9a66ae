#include "policy/priority_layer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace policy {

std::string_view ToString(PriorityVariant v) {
  return v == PriorityVariant::kPaper ? "paper" : "projected";
}

PriorityVariant ParsePriorityVariant(std::string_view s) {
  if (s == "paper") return PriorityVariant::kPaper;
  if (s == "projected") return PriorityVariant::kProjected;
  throw std::invalid_argument("unknown priority variant '" + std::string(s) +
                              "' (known: paper, projected)");
}

namespace {

[[noreturn]] void Bad(const std::string& field, std::size_t index, const std::string& why) {
  throw std::invalid_argument("UpdatePriorities: " + field + "[" + std::to_string(index) +
                              "] " + why);
}

void CheckSize(const char* field, std::size_t got, std::size_t want) {
  if (got != want) {
    throw std::invalid_argument(std::string("UpdatePriorities: ") + field + " has " +
                                std::to_string(got) + " entries, expected " +
                                std::to_string(want));
  }
}

void Validate(const PriorityConfig& cfg, const PriorityInput& in) {
  if (!(cfg.k_phi > 0.0 && cfg.k_phi < 1.0)) {
    throw std::invalid_argument("UpdatePriorities: k_phi must lie in (0, 1) (got " +
                                std::to_string(cfg.k_phi) + ")");
  }
  if (in.num_robots < 0 || in.num_objects < 0) {
    throw std::invalid_argument("UpdatePriorities: negative robot or object count");
  }
  const std::size_t N = in.num_robots, M = in.num_objects;
  CheckSize("phi", in.phi.size(), N * M);
  CheckSize("cbar", in.cbar.size(), N * M);
  CheckSize("target", in.target.size(), N);
  CheckSize("alpha", in.alpha.size(), N);
  CheckSize("beta", in.beta.size(), N);
  CheckSize("delivered", in.delivered.size(), M);
  for (std::size_t k = 0; k < N * M; ++k) {
    if (!std::isfinite(in.phi[k])) Bad("phi", k, "is not finite (" + std::to_string(in.phi[k]) + ")");
    if (in.cbar[k] < -1 || in.cbar[k] > 1) Bad("cbar", k, "must be -1, 0 or 1");
  }
  for (std::size_t i = 0; i < N; ++i) {
    if (in.alpha[i] != 0 && in.alpha[i] != 1) Bad("alpha", i, "must be 0 or 1");
    if (in.beta[i] != 0 && in.beta[i] != 1) Bad("beta", i, "must be 0 or 1");
    if (in.target[i] < -1 || in.target[i] >= static_cast<int>(M)) {
      Bad("target", i, "must be -1 or an object index below " + std::to_string(M));
    }
  }
  for (std::size_t l = 0; l < M; ++l) {
    if (in.delivered[l] > 1) Bad("delivered", l, "must be 0 or 1");
  }
}

}  // namespace

int ArgmaxTarget(std::span<const double> row, std::span<const unsigned char> delivered) {
  if (!delivered.empty() && delivered.size() != row.size()) {
    throw std::invalid_argument("ArgmaxTarget: " + std::to_string(row.size()) +
                                " priorities but " + std::to_string(delivered.size()) +
                                " delivery flags");
  }
  int best = -1;
  for (std::size_t l = 0; l < row.size(); ++l) {
    if (!delivered.empty() && delivered[l]) continue;
    if (!std::isfinite(row[l])) continue;
    if (best < 0 || row[l] > row[best]) best = static_cast<int>(l);
  }
  return best;
}

PriorityOutput UpdatePriorities(const PriorityConfig& cfg, const PriorityInput& in) {
  Validate(cfg, in);
  const int N = in.num_robots, M = in.num_objects;
  const double k = cfg.k_phi;
  PriorityOutput out;
  out.requests.assign(M, 0);
  for (int j = 0; j < N; ++j) {
    if (in.alpha[j] == 1 && in.target[j] >= 0) out.requests[in.target[j]] += 1;
  }
  out.phi_raw.assign(static_cast<std::size_t>(N) * M, 0.0);
  out.phi.assign(out.phi_raw.size(), 0.0);
  out.target.assign(N, -1);
  int undelivered = 0;
  for (int l = 0; l < M; ++l) undelivered += in.delivered[l] == 0;
  for (int i = 0; i < N; ++i) {
    const double sigma = cfg.communication && in.beta[i] == 1 ? 1.0 : 0.0;
    double* raw = out.phi_raw.data() + static_cast<std::size_t>(i) * M;
    double* phi = out.phi.data() + static_cast<std::size_t>(i) * M;
    const double* old = in.phi.data() + static_cast<std::size_t>(i) * M;
    const int* cbar = in.cbar.data() + static_cast<std::size_t>(i) * M;
    for (int l = 0; l < M; ++l) {
      raw[l] = in.delivered[l] ? 0.0
                               : (1.0 - k) * old[l] + k * (cbar[l] + sigma * out.requests[l]);
    }
    if (cfg.variant == PriorityVariant::kPaper) {
      double sum = 0;
      for (int l = 0; l < M; ++l) sum += raw[l];
      for (int l = 0; l < M; ++l) phi[l] = raw[l] / sum;  // may be negative, inf or NaN
      out.target[i] = ArgmaxTarget({phi, static_cast<std::size_t>(M)});
    } else {
      if (undelivered == 0) continue;  // phi = 0, no target
      double sum = 0;
      for (int l = 0; l < M; ++l) {
        if (raw[l] < 0) raw[l] = 0;
        sum += raw[l];
      }
      // A huge but finite phi can overflow the sum to +inf (then every phi would be 0): in
      // that case normalize by the row maximum first. The ordinary path is untouched.
      // (Dividing by the maximum, not multiplying by its inverse, which could be denormal.)
      double max = 1.0;
      if (!std::isfinite(sum)) {
        max = 0;
        for (int l = 0; l < M; ++l) max = std::max(max, raw[l]);
        sum = 0;
        for (int l = 0; l < M; ++l) sum += raw[l] / max;
      }
      for (int l = 0; l < M; ++l) {
        phi[l] = in.delivered[l] ? 0.0 : (sum > 0 ? raw[l] / max / sum : 1.0 / undelivered);
      }
      out.target[i] = ArgmaxTarget({phi, static_cast<std::size_t>(M)}, in.delivered);
    }
  }
  return out;
}

PriorityOutput InitialPriorities(int num_robots, std::span<const unsigned char> delivered) {
  if (num_robots < 0) throw std::invalid_argument("InitialPriorities: negative robot count");
  for (std::size_t l = 0; l < delivered.size(); ++l) {
    if (delivered[l] > 1) {
      throw std::invalid_argument("InitialPriorities: delivered[" + std::to_string(l) +
                                  "] must be 0 or 1");
    }
  }
  const int M = static_cast<int>(delivered.size());
  int undelivered = 0;
  for (unsigned char d : delivered) undelivered += d == 0;
  PriorityOutput out;
  out.requests.assign(M, 0);
  out.phi.assign(static_cast<std::size_t>(num_robots) * M, 0.0);
  out.target.assign(num_robots, -1);
  for (int i = 0; i < num_robots; ++i) {
    for (int l = 0; l < M; ++l) {
      if (!delivered[l]) out.phi[static_cast<std::size_t>(i) * M + l] = 1.0 / undelivered;
    }
    out.target[i] = ArgmaxTarget({out.phi.data() + static_cast<std::size_t>(i) * M,
                                  static_cast<std::size_t>(M)}, delivered);
  }
  out.phi_raw = out.phi;
  return out;
}

std::vector<int> MapCommands(int M, std::span<const int> ids, std::span<const int> c) {
  if (M < 0) throw std::invalid_argument("MapCommands: negative object count");
  if (ids.size() != c.size()) {
    throw std::invalid_argument("MapCommands: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(c.size()) + " commands");
  }
  std::vector<int> cbar(M, 0);
  std::vector<unsigned char> seen(M, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] == -1) continue;
    if (ids[k] < 0 || ids[k] >= M) {
      throw std::invalid_argument("MapCommands: ids[" + std::to_string(k) + "] = " +
                                  std::to_string(ids[k]) + " is not an object index");
    }
    if (seen[ids[k]]) {
      throw std::invalid_argument("MapCommands: object " + std::to_string(ids[k]) +
                                  " appears twice among the neighbours");
    }
    if (c[k] != -1 && c[k] != 1) {
      throw std::invalid_argument("MapCommands: c[" + std::to_string(k) + "] must be -1 or 1");
    }
    seen[ids[k]] = 1;
    cbar[ids[k]] = c[k];
  }
  return cbar;
}

}  // namespace policy
