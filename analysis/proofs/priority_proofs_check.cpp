// The concrete side of the priority proofs: names, the invariants checked on doubles (used to
// replay Z3's counterexamples), and the expected state of a report. No Z3 here.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "analysis/proofs/priority_proofs.h"

namespace analysis {

std::string_view ToString(ProofProperty p) {
  switch (p) {
    case ProofProperty::kI1Simplex: return "I1";
    case ProofProperty::kI2Delivered: return "I2";
    case ProofProperty::kI3Target: return "I3";
    case ProofProperty::kControlFalse: return "control";
  }
  return "?";
}

std::string_view Describe(ProofProperty p) {
  switch (p) {
    case ProofProperty::kI1Simplex:
      return "phi_i >= 0 with sum 1 if some object is undelivered; phi_i = 0, target -1 if none";
    case ProofProperty::kI2Delivered: return "phi_i^l = 0 for every delivered object l";
    case ProofProperty::kI3Target:
      return "target = undelivered argmax, lowest index on ties (-1 if all delivered)";
    case ProofProperty::kControlFalse:
      return "deliberately false: phi_i^l <= 1/2 (must yield a counterexample)";
  }
  return "?";
}

std::string_view ToString(ProofOutcome o) {
  switch (o) {
    case ProofOutcome::kProved: return "proved";
    case ProofOutcome::kCounterexample: return "counterexample";
    case ProofOutcome::kUnknown: return "unknown";
  }
  return "?";
}

namespace {

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string Entry(int i, int l, double x) {
  return "phi[" + std::to_string(i) + "][" + std::to_string(l) + "] = " + Num(x);
}

std::string CheckRow(ProofProperty property, int i, int M, const double* phi, int target,
                     const std::vector<unsigned char>& delivered) {
  const std::string robot = "robot " + std::to_string(i) + ": ";
  bool any_undelivered = false;
  for (int l = 0; l < M; ++l) any_undelivered = any_undelivered || delivered[l] == 0;
  switch (property) {
    case ProofProperty::kI1Simplex:
      if (!any_undelivered) {
        for (int l = 0; l < M; ++l) {
          if (phi[l] != 0) return robot + "every object delivered but " + Entry(i, l, phi[l]);
        }
        if (target != -1) {
          return robot + "every object delivered but target " + std::to_string(target);
        }
        return "";
      } else {
        double sum = 0;
        for (int l = 0; l < M; ++l) {
          if (!std::isfinite(phi[l])) return robot + Entry(i, l, phi[l]) + " is not finite";
          if (phi[l] < 0) return robot + Entry(i, l, phi[l]) + " < 0";
          sum += phi[l];
        }
        if (std::fabs(sum - 1) > 1e-9) return robot + "sum of phi = " + Num(sum) + " != 1";
        return "";
      }
    case ProofProperty::kI2Delivered:
      for (int l = 0; l < M; ++l) {
        if (delivered[l] && phi[l] != 0) {
          return robot + "object " + std::to_string(l) + " delivered but " + Entry(i, l, phi[l]);
        }
      }
      return "";
    case ProofProperty::kI3Target:
      if (!any_undelivered) {
        return target == -1 ? "" : robot + "every object delivered but target " +
                                       std::to_string(target);
      }
      if (target < 0 || target >= M) {
        return robot + "target " + std::to_string(target) + " although an object is undelivered";
      }
      if (delivered[target]) return robot + "target " + std::to_string(target) + " is delivered";
      for (int m = 0; m < M; ++m) {
        if (delivered[m]) continue;
        if (!(phi[target] >= phi[m])) {
          return robot + "target " + std::to_string(target) + " but " + Entry(i, m, phi[m]) +
                 " > " + Entry(i, target, phi[target]);
        }
        if (m < target && !(phi[target] > phi[m])) {
          return robot + "target " + std::to_string(target) + " ties with lower index " +
                 std::to_string(m) + " (" + Entry(i, m, phi[m]) + ")";
        }
      }
      return "";
    case ProofProperty::kControlFalse:
      for (int l = 0; l < M; ++l) {
        if (!(phi[l] <= 0.5)) return robot + Entry(i, l, phi[l]) + " > 1/2";
      }
      return "";
  }
  return "";
}

}  // namespace

std::string CheckPriorityProperty(ProofProperty property, int num_robots, int num_objects,
                                  const std::vector<double>& phi, const std::vector<int>& target,
                                  const std::vector<unsigned char>& delivered) {
  if (num_robots < 0 || num_objects < 0 ||
      phi.size() != static_cast<std::size_t>(num_robots) * num_objects ||
      target.size() != static_cast<std::size_t>(num_robots) ||
      delivered.size() != static_cast<std::size_t>(num_objects)) {
    throw std::invalid_argument(
        "CheckPriorityProperty: sizes do not match N = " + std::to_string(num_robots) +
        ", M = " + std::to_string(num_objects) + " (phi " + std::to_string(phi.size()) +
        ", target " + std::to_string(target.size()) + ", delivered " +
        std::to_string(delivered.size()) + ")");
  }
  for (int i = 0; i < num_robots; ++i) {
    const std::string v =
        CheckRow(property, i, num_objects, phi.data() + static_cast<std::size_t>(i) * num_objects,
                 target[i], delivered);
    if (!v.empty()) return v;
  }
  return "";
}

bool IsExpectedState(const ProofReport& report, std::vector<std::string>* problems) {
  bool ok = true;
  auto fail = [&](const ProofResult& r, const std::string& why) {
    ok = false;
    if (problems) {
      problems->push_back(std::string(policy::ToString(r.variant)) + " " +
                          std::string(ToString(r.property)) + " M=" +
                          std::to_string(r.num_objects) + " N=" + std::to_string(r.num_robots) +
                          ": " + why);
    }
  };
  auto confirmed = [](const ProofResult& r) {
    return r.outcome == ProofOutcome::kCounterexample && r.counterexample &&
           r.counterexample->confirmed;
  };
  // Paper sizes that have at least one confirmed counterexample, and those seen at all.
  std::vector<std::pair<int, int>> paper_sizes, paper_confirmed;
  for (const ProofResult& r : report.results) {
    if (r.outcome == ProofOutcome::kUnknown) {
      fail(r, "unknown (" + r.note + ")");
      continue;
    }
    if (r.property == ProofProperty::kControlFalse) {
      if (!confirmed(r)) fail(r, "the false control property was not refuted by a replay");
      continue;
    }
    if (r.variant == policy::PriorityVariant::kProjected) {
      if (r.outcome != ProofOutcome::kProved) fail(r, "not proved for the projected variant");
      continue;
    }
    const std::pair<int, int> size{r.num_objects, r.num_robots};
    if (std::find(paper_sizes.begin(), paper_sizes.end(), size) == paper_sizes.end()) {
      paper_sizes.push_back(size);
    }
    if (r.outcome == ProofOutcome::kCounterexample && !confirmed(r)) {
      fail(r, "counterexample not confirmed by the C++ replay");
    }
    if (confirmed(r)) paper_confirmed.push_back(size);
  }
  for (const auto& size : paper_sizes) {
    if (std::find(paper_confirmed.begin(), paper_confirmed.end(), size) == paper_confirmed.end()) {
      ok = false;
      if (problems) {
        problems->push_back("paper M=" + std::to_string(size.first) + " N=" +
                            std::to_string(size.second) + ": no confirmed counterexample");
      }
    }
  }
  return ok;
}

}  // namespace analysis
