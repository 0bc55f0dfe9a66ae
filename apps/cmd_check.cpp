// `tihdp check`: scaffolding, replaced by the real command (issue 3).

#include "apps/commands.h"

namespace apps {

void AddCheckCommand(CLI::App& app, const std::string&, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("check", "(not built yet)");
  cmd->callback([exit_code]() { *exit_code = 1; });
}

}  // namespace apps
