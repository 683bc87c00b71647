// equivbench: the command line (README.md, section "The command"). The subcommands live in cli_study.cc,
// cli_tools.cc and cli_robot.cc; this file parses, runs the chosen one and maps errors to exit statuses.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cell_exec.h"
#include "cli.h"
#include "exit_status.h"
#include "study.h"

using namespace equivbench;

int main(int argc, char** argv) {
  CLI::App app{"EquivBench: the EquivAct comparison matrix as a benchmark harness"};
  app.footer(exit_status_help());
  app.require_subcommand(1);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

  CommandRun chosen;
  add_study_commands(app, &chosen, command_line);
  add_tool_commands(app, &chosen);
#ifdef EQUIVBENCH_WITH_REMOTE
  add_robot_commands(app, &chosen);
#endif
  std::string spec;
  auto* exec = app.add_subcommand("exec-cell", "run one cell (the runner's child process)");
  exec->group("");  // internal
  exec->add_option("spec", spec)->required();
  exec->callback([&] { chosen = [&] { return exec_cell(spec); }; });

  CLI11_PARSE(app, argc, argv);
  try {
    return chosen ? chosen() : kExitOk;
  } catch (const StudyError& e) {
    std::cerr << "error: " << e.what() << "\nnothing was run.\n";
    return kExitInvalidStudy;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitError;
  }
}
