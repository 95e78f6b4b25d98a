// `volscene generate KIND OUT.nrrd [--dims N|XxYxZ] [--gzip]`: writes a procedural volume.
#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tools/commands.h"

namespace volscene {
namespace {

bool parseDims(std::string_view text, glm::ivec3& dims) {
  int values[3] = {0, 0, 0};
  int count = 0;
  const char* at = text.data();
  const char* end = text.data() + text.size();
  while (at < end && count < 3) {
    auto [next, error] = std::from_chars(at, end, values[count]);
    if (error != std::errc() || values[count] <= 0 || values[count] > 4096) return false;
    ++count;
    at = next;
    if (at < end && *at != 'x') return false;
    if (at < end) ++at;
  }
  if (at != end || (count != 1 && count != 3)) return false;
  dims = count == 1 ? glm::ivec3(values[0]) : glm::ivec3(values[0], values[1], values[2]);
  return true;
}

}  // namespace

int runGenerate(int argc, char** argv) {
  std::string kindName, out;
  glm::ivec3 dims(128);
  bool gzip = false;
  for (int i = 0; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--gzip") {
      gzip = true;
    } else if (arg == "--dims" && i + 1 < argc) {
      if (!parseDims(argv[++i], dims)) {
        std::fprintf(stderr, "volscene generate: --dims wants N or XxYxZ (1..4096), got \"%s\"\n",
                     argv[i]);
        return 2;
      }
    } else if (kindName.empty()) {
      kindName = arg;
    } else if (out.empty()) {
      out = arg;
    } else {
      std::fprintf(stderr, "volscene generate: unexpected argument \"%s\"\n", argv[i]);
      return 2;
    }
  }
  auto kind = generatedVolumeFromName(kindName);
  if (!kind || out.empty()) {
    std::fprintf(stderr,
                 "usage: volscene generate KIND OUT.nrrd [--dims N|XxYxZ] [--gzip]\nkinds:");
    for (const auto& [name, unused] : generatedVolumeNames())
      std::fprintf(stderr, " %.*s", int(name.size()), name.data());
    std::fprintf(stderr, "\n");
    return 2;
  }
  auto volume = generateVolume(*kind, dims);
  std::string error = writeNrrd(out, *volume, gzip);
  if (!error.empty()) {
    std::fprintf(stderr, "volscene generate: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace volscene
