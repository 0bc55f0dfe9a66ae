// Text and JSON forms of a ProofReport (see reports/proof_report.h).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/detail/json.h"
#include "reports/output.h"
#include "reports/proof_report.h"

namespace reports {
namespace {

using namespace analysis;  // NOLINT: the formatter names many proof types.

using policy::PriorityVariant;

std::string Short(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

template <typename T>
std::string List(const T* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t k = 0; k < n; ++k) {
    if (k) s += ", ";
    if constexpr (std::is_floating_point_v<T>) {
      s += Short(v[k]);
    } else {
      s += std::to_string(static_cast<long long>(v[k]));
    }
  }
  return s + "]";
}

std::string PadLeft(const std::string& s, std::size_t width) { return Pad(s, width, true); }

std::string ReplayCell(const ProofResult& r) {
  if (!r.counterexample) return r.note;
  const ProofCounterexample& c = *r.counterexample;
  if (c.confirmed) return "confirmed: " + c.violation;
  if (!c.pre_state_valid) return "NOT confirmed: the pre-state does not hold in doubles";
  return "NOT confirmed: the C++ output satisfies the property";
}

void WriteCounterexample(std::ostringstream& out, const ProofResult& r) {
  const ProofCounterexample& c = *r.counterexample;
  const policy::PriorityInput& in = c.input;
  const policy::PriorityOutput& o = c.output;
  const int N = in.num_robots, M = in.num_objects;
  out << policy::ToString(r.variant) << " " << ToString(r.property) << " M=" << M << " N=" << N
      << ": " << ReplayCell(r) << "\n";
  out << "  witness: " << c.witness << "; k_phi = " << Short(c.k_phi) << " (exact " << c.k_exact
      << "), communication on\n";
  out << "  delivered before " << List(c.delivered_before.data(), M) << ", after "
      << List(in.delivered.data(), M) << "\n";
  out << "  input (pre-state " << (c.pre_state_valid ? "satisfies" : "VIOLATES")
      << " I1-I3 in doubles):\n";
  for (int i = 0; i < N; ++i) {
    const std::size_t row = static_cast<std::size_t>(i) * M;
    std::string exact;
    for (int l = 0; l < M; ++l) exact += (l ? " " : "") + c.phi_exact[row + l];
    out << "    robot " << i << ": phi " << List(in.phi.data() + row, M) << " (exact " << exact
        << "), target " << in.target[i] << ", cbar " << List(in.cbar.data() + row, M)
        << ", alpha " << in.alpha[i] << ", beta " << in.beta[i] << "\n";
  }
  if (o.phi.empty()) return;
  out << "  C++ replay, policy::UpdatePriorities(" << policy::ToString(r.variant)
      << "): requests " << List(o.requests.data(), M) << "\n";
  for (int i = 0; i < N; ++i) {
    const std::size_t row = static_cast<std::size_t>(i) * M;
    out << "    robot " << i << ": phi_raw " << List(o.phi_raw.data() + row, M) << ", phi "
        << List(o.phi.data() + row, M) << ", target " << o.target[i] << "\n";
  }
}

using detail::JsonNumber;

nlohmann::json Numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(JsonNumber(x));
  return a;
}

template <typename T>
nlohmann::json Ints(const std::vector<T>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (T x : v) a.push_back(static_cast<int>(x));
  return a;
}

}  // namespace

std::string FormatProofReportText(const ProofReport& report) {
  std::ostringstream out;
  const ProofOptions& o = report.options;
  out << "Priority-layer proofs (Z3 " << report.z3_version << "): one update step, k_phi in "
      << "(0, 1) free, communication on, arbitrary delivery masks before/after,\n"
      << "M = 1.." << o.max_objects << " objects, N = 1.." << o.max_robots
      << " robots, timeout " << o.timeout_ms << " ms per query.\n";
  for (ProofProperty p : {ProofProperty::kI1Simplex, ProofProperty::kI2Delivered,
                          ProofProperty::kI3Target, ProofProperty::kControlFalse}) {
    if (p == ProofProperty::kControlFalse && !o.include_control) continue;
    out << "  " << Pad(std::string(ToString(p)), 8) << Describe(p) << "\n";
  }
  out << "\n" << Pad("variant", 11) << Pad("prop", 9) << PadLeft("M", 2) << PadLeft("N", 3)
      << "  " << Pad("result", 15) << PadLeft("solver ms", 10) << PadLeft("replay ms", 10)
      << "  replay in C++ / note\n";
  int proved = 0, cex = 0, confirmed = 0, unknown = 0;
  for (const ProofResult& r : report.results) {
    proved += r.outcome == ProofOutcome::kProved;
    cex += r.outcome == ProofOutcome::kCounterexample;
    confirmed += r.counterexample && r.counterexample->confirmed;
    unknown += r.outcome == ProofOutcome::kUnknown;
    out << Pad(std::string(policy::ToString(r.variant)), 11)
        << Pad(std::string(ToString(r.property)), 9) << PadLeft(std::to_string(r.num_objects), 2)
        << PadLeft(std::to_string(r.num_robots), 3) << "  "
        << Pad(std::string(ToString(r.outcome)), 15) << PadLeft(Fixed(r.solver_ms, 1), 10)
        << PadLeft(r.counterexample ? Fixed(r.witness_ms, 1) : "", 10) << "  " << ReplayCell(r)
        << "\n";
  }

  // Solver time per size, summed over the properties (main queries only), one grid per variant.
  std::map<PriorityVariant, std::map<std::pair<int, int>, double>> grid;
  for (const ProofResult& r : report.results) {
    grid[r.variant][{r.num_objects, r.num_robots}] += r.solver_ms;
  }
  for (PriorityVariant variant : o.variants) {
    const auto found = grid.find(variant);
    if (found == grid.end()) continue;
    const auto& cells = found->second;
    out << "\nSolver ms per size, " << policy::ToString(variant)
        << " (sum over properties; rows M, columns N)\n" << PadLeft("M\\N", 5);
    for (int n = 1; n <= o.max_robots; ++n) out << PadLeft(std::to_string(n), 9);
    out << "\n";
    for (int m = 1; m <= o.max_objects; ++m) {
      out << PadLeft(std::to_string(m), 5);
      for (int n = 1; n <= o.max_robots; ++n) {
        const auto it = cells.find({m, n});
        out << PadLeft(it == cells.end() ? "-" : Fixed(it->second, 1), 9);
      }
      out << "\n";
    }
  }

  // One counterexample of each (variant, property) in full; JSON has all of them. Shown is the
  // first with a finite C++ output (a wrong value says more than 0/0), else the first with an
  // undelivered object after the step, else the first.
  std::vector<std::pair<PriorityVariant, ProofProperty>> keys;
  std::vector<const ProofResult*> chosen;
  std::vector<int> score;
  for (const ProofResult& r : report.results) {
    if (!r.counterexample) continue;
    const ProofCounterexample& c = *r.counterexample;
    bool finite = true, undelivered = false;
    for (double x : c.output.phi) finite = finite && std::isfinite(x);
    for (unsigned char d : c.input.delivered) undelivered = undelivered || d == 0;
    const int sc = 2 * finite + undelivered;
    const std::pair<PriorityVariant, ProofProperty> key{r.variant, r.property};
    const std::size_t k = std::find(keys.begin(), keys.end(), key) - keys.begin();
    if (k == keys.size()) {
      keys.push_back(key);
      chosen.push_back(&r);
      score.push_back(sc);
    } else if (sc > score[k]) {
      chosen[k] = &r;
      score[k] = sc;
    }
  }
  if (!chosen.empty()) {
    out << "\nCounterexamples (one per variant and property; the JSON has all of them):\n";
  }
  for (const ProofResult* r : chosen) WriteCounterexample(out, *r);

  std::vector<std::string> problems;
  const bool expected = IsExpectedState(report, &problems);
  out << "\n" << report.results.size() << " queries: " << proved << " proved, " << cex
      << " counterexamples (" << confirmed << " confirmed by replay), " << unknown
      << " unknown; " << Fixed(report.total_ms / 1000.0, 2) << " s in total.\n";
  out << "Expected state (projected proved, paper refuted with a confirmed replay): "
      << (expected ? "yes" : "NO") << "\n";
  for (const std::string& p : problems) out << "  " << p << "\n";
  return out.str();
}

std::string FormatProofReportJson(const ProofReport& report) {
  nlohmann::json j;
  j["z3_version"] = report.z3_version;
  nlohmann::json variants = nlohmann::json::array();
  for (PriorityVariant v : report.options.variants) variants.push_back(policy::ToString(v));
  j["options"] = {{"max_objects", report.options.max_objects},
                  {"max_robots", report.options.max_robots},
                  {"timeout_ms", report.options.timeout_ms},
                  {"include_control", report.options.include_control},
                  {"variants", variants}};
  j["total_ms"] = report.total_ms;
  std::vector<std::string> problems;
  j["expected_state"] = IsExpectedState(report, &problems);
  j["problems"] = problems;
  nlohmann::json results = nlohmann::json::array();
  for (const ProofResult& r : report.results) {
    nlohmann::json e = {{"property", ToString(r.property)},
                        {"statement", Describe(r.property)},
                        {"variant", policy::ToString(r.variant)},
                        {"num_objects", r.num_objects},
                        {"num_robots", r.num_robots},
                        {"outcome", ToString(r.outcome)},
                        {"solver_ms", r.solver_ms},
                        {"witness_ms", r.witness_ms},
                        {"note", r.note}};
    if (r.counterexample) {
      const ProofCounterexample& c = *r.counterexample;
      e["counterexample"] = {
          {"k_phi", JsonNumber(c.k_phi)},
          {"k_exact", c.k_exact},
          {"communication", true},
          {"witness", c.witness},
          {"delivered_before", Ints(c.delivered_before)},
          {"input",
           {{"num_robots", c.input.num_robots},
            {"num_objects", c.input.num_objects},
            {"phi", Numbers(c.input.phi)},
            {"phi_exact", c.phi_exact},
            {"target", c.input.target},
            {"cbar", c.input.cbar},
            {"alpha", c.input.alpha},
            {"beta", c.input.beta},
            {"delivered", Ints(c.input.delivered)}}},
          {"output",
           {{"phi_raw", Numbers(c.output.phi_raw)},
            {"phi", Numbers(c.output.phi)},
            {"target", c.output.target},
            {"requests", c.output.requests}}},
          {"pre_state_valid", c.pre_state_valid},
          {"confirmed", c.confirmed},
          {"violation", c.violation}};
    }
    results.push_back(std::move(e));
  }
  j["results"] = std::move(results);
  return detail::DumpJson(j);
}

}  // namespace reports
