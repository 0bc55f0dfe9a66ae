// tihdp: train, verify and audit multi-robot cooperative-transport policies.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "apps/commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "tihdp: simulate, evaluate and audit TIHDP multi-robot cooperative transport.\n"
      "Exit codes: 0 ok, 1 failure or finding, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tihdp 0.1.0");
  const std::string command_line = apps::JoinArgs(argc, argv);
  int exit_code = 0;
  apps::AddEvalCommand(app, command_line, &exit_code);
  apps::AddRolloutCommand(app, command_line, &exit_code);
  apps::AddScenarioCommand(app, &exit_code);
  apps::AddCheckCommand(app, command_line, &exit_code);
  apps::AddProveCommand(app, command_line, &exit_code);
  apps::AddTrainCommand(app, &exit_code);
  apps::AddAuditCommand(app, command_line, &exit_code);
  apps::AddFalsifyCommand(app, command_line, &exit_code);
  apps::AddReportCommand(app, command_line, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tihdp: error: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
