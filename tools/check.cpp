// `volscene check [--print] WORLD…`: parse and validate worlds, print their diagnostics and
// sizes; with --print, the normalised world instead of the sizes. A volume file (or DICOM
// folder) is checked as the world built around it.
#include <cstdio>
#include <cstring>

#include "parser/parser.h"
#include "parser/writer.h"
#include "runtime/scene_walk.h"
#include "runtime/volume_cache.h"
#include "runtime/volume_world.h"
#include "tools/commands.h"

namespace volscene {
namespace {

// One line per volume file the world names: what it holds, or why it cannot be read.
// Returns false when any named volume has an error.
bool reportVolumes(const Scene& scene, VolumeCache& cache) {
  bool ok = true;
  for (const VolumeReference& ref : volumeReferences(scene)) {
    if (ref.path.empty()) {
      std::printf("  volume %s: not a local file, skipped\n", ref.url.c_str());
      continue;
    }
    VolumeReadResult read = cache.get(ref.path);
    if (read.volume) {
      std::printf("  volume %s: %s\n", ref.url.c_str(), describeVolume(*read.volume).c_str());
    } else {
      std::printf("  volume %s: %s\n", ref.url.c_str(), read.error->str().c_str());
      ok = false;
    }
  }
  return ok;
}

}  // namespace

/// Runs `volscene check [--print] FILE…`; returns 1 if any file has errors, 2 on bad usage.
int runCheck(int argc, char** argv) {
  const bool print = argc > 0 && std::strcmp(argv[0], "--print") == 0;
  if (print) {
    --argc;
    ++argv;
  }
  if (argc < 1) {
    std::fprintf(stderr, "usage: volscene check [--print] WORLD...\n");
    return 2;
  }
  int status = 0;
  VolumeCache volumes;
  for (int i = 0; i < argc; ++i) {
    ParseResult result =
        isVolumePath(argv[i]) ? openVolumeAsWorld(argv[i], volumes) : loadWorld(argv[i]);
    // Diagnostics go to stderr with --print, so that stdout holds only the world.
    std::fputs(result.diagnostics.str().c_str(), print ? stderr : stdout);
    if (print)
      std::fputs(writeWorld(*result.scene).c_str(), stdout);
    else
      std::printf("%s: %zu nodes, %zu routes, %zu errors, %zu warnings\n", argv[i],
                  result.scene->nodeCount(), result.scene->routes.size(),
                  result.diagnostics.errorCount(), result.diagnostics.warningCount());
    if (!print && !reportVolumes(*result.scene, volumes)) status = 1;
    if (!result.ok()) status = 1;
  }
  return status;
}

}  // namespace volscene
