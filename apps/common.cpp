#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <thread>

#include "analysis/optimality/teams.h"
#include "apps/commands.h"
#include "policy/learned/loaded_policy.h"
#include "policy/team_policy.h"

namespace apps {

policy::TeamSpec TeamArgs::Spec(const std::string& name, std::uint64_t seed) const {
  policy::TeamSpec s;
  s.name = name;
  s.seed = seed;
  s.priority.variant = policy::ParsePriorityVariant(variant);
  s.priority.communication = !no_com;
  s.priority.k_phi = k_phi;
  s.shield.enabled = shield;
  return s;
}

void AddTeamOptions(CLI::App* cmd, TeamArgs& args) {
  cmd->add_option("--variant", args.variant,
                  "Priority layer variant of teams that have one (prioritized; learned "
                  "policies run projected only)")
      ->check(CLI::IsMember({"paper", "projected"}))
      ->capture_default_str();
  cmd->add_flag("--no-com", args.no_com, "Switch the priority layer's communication off");
  args.k_phi_option = cmd->add_option("--k-phi", args.k_phi,
                                      "Priority layer time constant k_phi, in (0, 1) (Table II: "
                                      "0.1; a --policy file: the k_phi it was trained with)")
                          ->capture_default_str();
  cmd->add_flag("--shield", args.shield,
                "Run every team under the safety shield (policy/shield.h): each step, a robot's "
                "command that could break a barrier condition (robot clearance, non-target "
                "contact, walls, impact speed) is replaced by the closest one that keeps them");
}

std::optional<policy::TeamSpec> MakeTeamSpec(const TeamArgs& args, const std::string& name,
                                             std::uint64_t seed, const char* prefix) {
  try {
    policy::TeamSpec spec = args.Spec(name, seed);
    policy::ValidateTeamSpec(spec);
    return spec;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return std::nullopt;
  }
}

void AddPolicyOption(CLI::App* cmd, std::vector<std::string>& files, const std::string& help) {
  cmd->add_option("--policy", files, help)->allow_extra_args(false)->delimiter(',');
}

std::string PolicyLabel(const policy::PolicyInfo& info, const policy::TeamSpec& spec) {
  std::string label(policy::ToString(info.config.method));
  if (info.config.method == policy::Method::kTihdp && !spec.priority.communication) {
    label += " --no-com";
  }
  return label + " (" + spec.policy_file + ")";
}

std::optional<PolicyTeam> MakePolicyTeam(const TeamArgs& args, const std::string& file,
                                         std::uint64_t seed, const char* prefix) {
  PolicyTeam team;
  team.spec = args.Spec("learned", seed);
  team.spec.policy_file = file;
  try {
    // The one read of the file: every team of every run shares it (TeamSpec::policy).
    team.spec.policy = policy::LoadPolicy(file);  // "policy file 'F': ..."
    team.info = team.spec.policy->info();
    if (args.k_phi_option == nullptr || args.k_phi_option->count() == 0) {
      team.spec.priority.k_phi = team.info.config.k_phi;
    }
    // Only TIHDP with communication communicates (policy/learned/hierarchy.h): record what runs.
    if (team.info.config.method != policy::Method::kTihdp) team.spec.priority.communication = false;
    policy::ValidateTeamSpec(team.spec);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return std::nullopt;
  }
  team.label = PolicyLabel(team.info, team.spec);
  return team;
}

std::optional<std::string> PolicyApplicability(const PolicyTeam& team, const model::Model& model,
                                               const char* prefix) {
  const std::string why = policy::NotApplicable(team.info, model);
  if (!why.empty()) return why;
  // Building the team (from the loaded policy: no file is read) checks the priority settings
  // against the policy, so a team that would fail inside a run fails here.
  try {
    policy::MakeTeam(team.spec, model, 1);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    const std::string file = "policy file '" + team.spec.policy_file + "'";
    std::fprintf(stderr, "%s%s%s\n", prefix, what.rfind(file, 0) == 0 ? "" : (file + ": ").c_str(),
                 what.c_str());
    return std::nullopt;
  }
  return std::string();
}

bool ParseSeed(const std::string& text, std::uint64_t* seed) {
  // from_chars takes no sign, no space and no exponent, and reports overflow: exactly the
  // decimal integers of [0, 2^64 - 1].
  if (text.empty() || text.size() > 20) return false;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v, 10);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  *seed = v;
  return true;
}

CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t& seed, const std::string& help) {
  // A transform, not a check: the text is rewritten to its canonical decimal form before
  // CLI11 converts it, because CLI11 converts integers with strtoull(text, 0), which reads a
  // leading 0 as octal ("010" would run as seed 8) and a leading 0x as hexadecimal.
  CLI::Validator seed_check(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        if (!ParseSeed(text, &v)) {
          return "'" + text + "' is not a seed: expected a decimal integer in [0, " +
                 std::to_string(UINT64_MAX) + "]";
        }
        text = std::to_string(v);
        return {};
      },
      "UINT64");
  return cmd->add_option("--seed", seed, help)->transform(seed_check)->capture_default_str();
}

CLI::Validator FiniteTolerance(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        double v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        const bool parsed = ec == std::errc() && end == text.data() + text.size();
        if (parsed && std::isfinite(v) && (positive ? v > 0 : v >= 0)) return {};
        return "'" + text + "' is not a tolerance: expected a finite number " +
               (positive ? "> 0" : ">= 0");
      },
      positive ? "POSITIVE FINITE" : "NONNEGATIVE FINITE");
}

CLI::Validator DecimalInRange(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v, 10);
        if (ec == std::errc() && end == text.data() + text.size() && v >= lo && v <= hi) {
          text = std::to_string(v);
          return {};
        }
        return "'" + text + "' is not a decimal integer in [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "]";
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

analysis::RunOptions MakeRunOptions(int episodes, std::uint64_t seed, int threads, int batch) {
  analysis::RunOptions o;
  o.episodes = episodes;
  o.seed = seed;
  o.num_threads = threads;
  o.max_batch = batch;
  o.make_team = analysis::optimality::MakeAnyTeam;  // every team, the weight-aware oracle included
  return o;
}

int DefaultThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::string JoinArgs(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}


}  // namespace apps
