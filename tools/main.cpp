// The `volscene` executable: one CLI11 parser over every subcommand, which refuses a
// command line it cannot use (exit 2) before any subcommand starts its work.
#include <cstdio>
#include <string>
#include <vector>

#include "tools/cli.h"

int main(int argc, char** argv) {
  CLI::App top{"volscene: VRML97 and X3D worlds with volumes as geometry", "volscene"};
  top.set_version_flag("--version", "volscene " VOLSCENE_VERSION);
  top.require_subcommand(1);
  const std::vector<volscene::Subcommand> commands = {
      volscene::addCheckCommand(top),    volscene::addRenderCommand(top),
      volscene::addViewCommand(top),     volscene::addBenchCommand(top),
      volscene::addGenerateCommand(top), volscene::addWorldCommand(top),
      volscene::addConvertCommand(top),
  };
  // CLI11 would only say that a subcommand is required when the first word names none.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const volscene::Subcommand& command : commands) {
      names += (names.empty() ? "" : ", ") + command.app->get_name();
      known = known || command.app->get_name() == argv[1];
    }
    if (!known) {
      std::fprintf(stderr,
                   "volscene: \"%s\" is not a subcommand (%s)\n"
                   "Run with --help for more information.\n",
                   argv[1], names.c_str());
      return 2;
    }
  }
  try {
    top.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and --version print to stdout and succeed; every other error is a usage error.
    return top.exit(e) == 0 ? 0 : 2;
  }
  for (const volscene::Subcommand& command : commands)
    if (command.app->parsed()) return command.run();
  return 2;
}
