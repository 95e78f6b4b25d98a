// `volscene check WORLD…`: parse and validate worlds, print their diagnostics and sizes.
#include <cstdio>

#include "parser/parser.h"
#include "tools/commands.h"

namespace volscene {

/// Runs `volscene check FILE…`; returns 1 if any file has errors, 2 on bad usage.
int runCheck(int argc, char** argv) {
  if (argc < 1) {
    std::fprintf(stderr, "usage: volscene check WORLD...\n");
    return 2;
  }
  int status = 0;
  for (int i = 0; i < argc; ++i) {
    ParseResult result = loadWorld(argv[i]);
    std::fputs(result.diagnostics.str().c_str(), stdout);
    std::printf("%s: %zu nodes, %zu routes, %zu errors, %zu warnings\n", argv[i],
                result.scene->nodeCount(), result.scene->routes.size(),
                result.diagnostics.errorCount(), result.diagnostics.warningCount());
    if (!result.ok()) status = 1;
  }
  return status;
}

}  // namespace volscene
