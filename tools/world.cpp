// `volscene world VOLUME -o OUT.wrl`: writes the world a volume file (or DICOM folder)
// opens as (runtime/volume_world.h), through the world writer, so that it can be edited.
#include <cstdio>
#include <memory>
#include <string>

#include "parser/writer.h"
#include "runtime/volume_world.h"
#include "tools/cli.h"

namespace volscene {
namespace {

struct WorldCommandOptions {
  std::string volume, out;
};

int writeVolumeWorld(const WorldCommandOptions& o) {
  VolumeCache cache;
  ParseResult world = openVolumeAsWorld(o.volume, cache, o.out);
  std::fputs(world.diagnostics.str().c_str(), stderr);
  if (!world.ok()) return 1;
  const std::string text = writeWorld(*world.scene);
  FILE* file = std::fopen(o.out.c_str(), "wb");
  bool written = file && std::fwrite(text.data(), 1, text.size(), file) == text.size();
  if (file) written = std::fclose(file) == 0 && written;
  if (!written) {
    std::fprintf(stderr, "volscene world: cannot write %s\n", o.out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Subcommand addWorldCommand(CLI::App& top) {
  auto o = std::make_shared<WorldCommandOptions>();
  CLI::App* app = top.add_subcommand(
      "world", "write the world a volume file (or DICOM folder) opens as, to edit it");
  app->add_option("VOLUME", o->volume, "a volume file, DICOM folder or DICOMDIR")->required();
  app->add_option("-o,--output", o->out, "the world file to write (its url is relative to it)")
      ->required()
      ->type_name("OUT.wrl");
  return {app, [o] { return writeVolumeWorld(*o); }};
}

}  // namespace volscene
