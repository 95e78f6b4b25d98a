// `volscene generate KIND OUT.nrrd [--dims N|XxYxZ] [--gzip]`: writes a procedural volume.
#include <charconv>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

#include "runtime/volume_generate.h"
#include "runtime/volume_write.h"
#include "tools/cli.h"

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

struct GenerateOptions {
  std::string kind, out;
  glm::ivec3 dims{128};
  bool gzip = false;
};

int generate(const GenerateOptions& o) {
  auto volume = generateVolume(*generatedVolumeFromName(o.kind), o.dims);
  std::string error = writeNrrd(o.out, *volume, o.gzip);
  if (!error.empty()) {
    std::fprintf(stderr, "volscene generate: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Subcommand addGenerateCommand(CLI::App& top) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* app = top.add_subcommand("generate", "write a procedural volume as NRRD");
  std::string kinds;
  for (const auto& [name, unused] : generatedVolumeNames())
    kinds += (kinds.empty() ? "" : " ") + std::string(name);
  app->add_option("KIND", o->kind, "what to generate: " + kinds)
      ->required()
      ->check(
          [kinds](const std::string& name) {
            return generatedVolumeFromName(name) ? std::string()
                                                 : "\"" + name + "\" is not one of: " + kinds;
          },
          "KIND");
  app->add_option("OUT", o->out, "the .nrrd file to write")->required();
  app->add_option_function<std::string>(
         "--dims",
         [o](const std::string& text) {
           if (!parseDims(text, o->dims))
             throw CLI::ValidationError("--dims",
                                        "wants N or XxYxZ (1..4096), got \"" + text + "\"");
         },
         "voxels per side")
      ->type_name("N|XxYxZ")
      ->default_str("128");
  app->add_flag("--gzip", o->gzip, "gzip-encode the voxels");
  return {app, [o] { return generate(*o); }};
}

}  // namespace volscene
