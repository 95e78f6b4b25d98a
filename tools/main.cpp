// The volscene command line: one subcommand per verb of SPEC §7.
#include <cstdio>
#include <string_view>

namespace volscene {
int runCheck(int argc, char** argv);
}

int main(int argc, char** argv) {
  const std::string_view command = argc > 1 ? argv[1] : "";
  if (command == "check") return volscene::runCheck(argc - 2, argv + 2);
  std::fprintf(stderr, "usage: volscene check WORLD...\n");
  return 2;
}
