// `volscene check [--print] WORLD…`: parse and validate worlds, print their diagnostics and
// sizes; with --print, the normalised world instead of the sizes.
#include <cstdio>
#include <memory>

#include "parser/parser.h"
#include "parser/writer.h"
#include "runtime/scene_walk.h"
#include "runtime/volume_cache.h"
#include "runtime/volume_world.h"
#include "tools/cli.h"

namespace volscene {
namespace {

struct CheckOptions {
  std::vector<std::string> worlds;
  bool print = false;
};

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

// Returns 1 if any world has errors.
int check(const CheckOptions& options) {
  int status = 0;
  VolumeCache volumes;
  for (const std::string& path : options.worlds) {
    ParseResult result = isVolumePath(path) ? openVolumeAsWorld(path, volumes) : loadWorld(path);
    // Diagnostics go to stderr with --print, so that stdout holds only the world.
    printDiagnostics(result.diagnostics, 0, path, options.print ? stderr : stdout);
    if (options.print)
      std::fputs(writeWorld(*result.scene).c_str(), stdout);
    else
      std::printf("%s: %zu nodes, %zu routes, %zu errors, %zu warnings\n", path.c_str(),
                  result.scene->nodeCount(), result.scene->routes.size(),
                  result.diagnostics.errorCount(), result.diagnostics.warningCount());
    if (!options.print && !reportVolumes(*result.scene, volumes)) status = 1;
    if (!result.ok()) status = 1;
  }
  return status;
}

}  // namespace

Subcommand addCheckCommand(CLI::App& top) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* app = top.add_subcommand(
      "check", "parse and validate worlds, report their volumes; exit 1 on errors");
  app->add_option("WORLD", options->worlds, "world files (.wrl, .x3dv, .x3d)")->required();
  app->add_flag("--print", options->print,
                "print the normalised world on stdout (diagnostics on stderr)");
  return {app, [options] { return check(*options); }};
}

}  // namespace volscene
