// The `volscene` executable: a thin dispatcher over the library's subcommands.
#include <cstdio>
#include <string_view>

#include "tools/commands.h"

namespace {

struct Command {
  std::string_view name;
  int (*run)(int, char**);
  std::string_view help;
};

constexpr Command commands[] = {
    {"check", volscene::runCheck, "[--print] WORLD... parse and validate; exit 1 on errors"},
    {"convert", volscene::runConvert,
     "IN OUT   rewrite a world as .x3d (XML), .x3dv or .wrl (z or .gz: gzip)"},
    {"render", volscene::runRender,
     "WORLD -o OUT [--size WxH] [--viewpoint NAME|N] [--method M] [--step S] [--preintegrated] "
     "[--frames N [--orbit DEG]] [--depth OUT.exr] [--threads N]"},
    {"view", volscene::runView,
     "WORLD [--method M] [--step S] [--size WxH] [--viewpoint NAME|N] [--screenshot FILE "
     "[--after N]] [--replay FILE] [--record FILE]   interactive window"},
    {"bench", volscene::runBenchCommand,
     "[WORLD...] --out DIR [--quick] [--size WxH] [--frames N] [--no-scaling] [--sweeps] "
     "[--readme README.md]"},
    {"generate", volscene::runGenerate,
     "KIND OUT.nrrd [--dims N|XxYxZ] [--gzip]   write a procedural volume"},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2)
    for (const Command& command : commands)
      if (command.name == argv[1]) return command.run(argc - 2, argv + 2);
  std::fprintf(stderr, "usage:\n");
  for (const Command& command : commands)
    std::fprintf(stderr, "  volscene %.*s %.*s\n", int(command.name.size()), command.name.data(),
                 int(command.help.size()), command.help.data());
  return 2;
}
