#include <ctime>
#include <thread>

#include "apps/commands.h"

namespace apps {

policy::PriorityConfig PriorityArgs::Config() const {
  policy::PriorityConfig c;
  c.variant = policy::ParsePriorityVariant(variant);
  c.communication = !no_com;
  return c;
}

void AddPriorityOptions(CLI::App* cmd, PriorityArgs& args) {
  cmd->add_option("--variant", args.variant,
                  "Priority layer variant of teams that have one (prioritized)")
      ->check(CLI::IsMember({"paper", "projected"}))
      ->capture_default_str();
  cmd->add_flag("--no-com", args.no_com, "Switch the priority layer's communication off");
}

analysis::RunOptions MakeRunOptions(int episodes, std::uint64_t seed, int threads, int batch,
                                    const PriorityArgs& priority) {
  analysis::RunOptions o;
  o.episodes = episodes;
  o.seed = seed;
  o.num_threads = threads;
  o.max_batch = batch;
  o.priority = priority.Config();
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
