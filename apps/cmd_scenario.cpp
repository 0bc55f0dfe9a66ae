// `tihdp scenario`: list the shipped scenarios, show one fully resolved, check a file.

#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace apps {

void AddScenarioCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("scenario", "List, show or check scenarios");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "List the shipped scenarios");
  list->callback([exit_code]() {
    for (const std::string& n : model::BuiltinScenarioNames()) {
      const model::Model m = model::Compile(model::LoadScenario(n));
      std::printf("%-22s %d robots, %dL %dM %dH  %s\n", n.c_str(), m.num_robots,
                  m.spec.objects.light, m.spec.objects.medium, m.spec.objects.heavy,
                  m.spec.description.c_str());
    }
    *exit_code = 0;
  });
  auto show_name = std::make_shared<std::string>();
  CLI::App* show = cmd->add_subcommand(
      "show", "Print a scenario with every default resolved, and its derived physics");
  show->add_option("scenario", *show_name, "Scenario name or YAML file")->required();
  show->callback([show_name, exit_code]() {
    try {
      const model::Model m = model::Compile(model::LoadScenario(*show_name));
      std::cout << model::SaveSpecToString(m.spec);
      std::printf("# derived: robots needed per class (light/medium/heavy): %d/%d/%d; "
                  "transportable objects: %d of %d\n",
                  m.class_robots_needed[0], m.class_robots_needed[1], m.class_robots_needed[2],
                  m.num_transportable, m.num_objects);
      *exit_code = 0;
    } catch (const model::SpecError& e) {
      std::fprintf(stderr, "tihdp scenario show: %s\n", e.what());
      *exit_code = 2;
    }
  });
  auto check_files = std::make_shared<std::vector<std::string>>();
  CLI::App* check = cmd->add_subcommand("check", "Validate scenario files (exit 2 on the first error)");
  check->add_option("files", *check_files, "YAML files or scenario names")->required();
  check->callback([check_files, exit_code]() {
    *exit_code = 0;
    for (const std::string& f : *check_files) {
      try {
        model::Compile(model::LoadScenario(f));
        std::printf("%s: ok\n", f.c_str());
      } catch (const model::SpecError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        *exit_code = 2;
      }
    }
  });
}

}  // namespace apps
