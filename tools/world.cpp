// `volscene world VOLUME -o OUT.wrl`: writes the world a volume file (or DICOM folder)
// opens as (runtime/volume_world.h), through the world writer, so that it can be edited.
#include <cstdio>
#include <string>
#include <string_view>

#include "parser/writer.h"
#include "runtime/volume_world.h"
#include "tools/commands.h"

namespace volscene {
namespace {

int usage(const std::string& message) {
  std::fprintf(stderr, "volscene world: %s\nusage: volscene world VOLUME -o OUT.wrl\n",
               message.c_str());
  return 2;
}

}  // namespace

int runWorld(int argc, char** argv) {
  std::string volume, out;
  for (int i = 0; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "-o") {
      if (i + 1 >= argc) return usage("missing value after -o");
      out = argv[++i];
    } else if (arg.starts_with("-")) {
      return usage("unknown option " + std::string(arg));
    } else if (volume.empty()) {
      volume = arg;
    } else {
      return usage("unexpected argument " + std::string(arg));
    }
  }
  if (volume.empty() || out.empty()) return usage("VOLUME and -o OUT.wrl are required");
  VolumeCache cache;
  ParseResult world = openVolumeAsWorld(volume, cache, out);
  std::fputs(world.diagnostics.str().c_str(), stderr);
  if (!world.ok()) return 1;
  const std::string text = writeWorld(*world.scene);
  FILE* file = std::fopen(out.c_str(), "wb");
  if (!file || std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    if (file) std::fclose(file);
    std::fprintf(stderr, "volscene world: cannot write %s\n", out.c_str());
    return 1;
  }
  if (std::fclose(file) != 0) {
    std::fprintf(stderr, "volscene world: cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace volscene
