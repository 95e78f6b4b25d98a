// `volscene convert IN OUT`: reads a world in either encoding and writes it in the encoding
// OUT's extension names: .x3d (X3D XML), .x3dv (X3D classic), .wrl (VRML97, or X3D classic
// when the world uses X3D), each gzip-compressed when it ends in z or .gz.
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "parser/parser.h"
#include "parser/writer.h"
#include "tools/cli.h"

namespace volscene {
namespace {

enum class Target { classic, x3dClassic, xml };

struct ConvertOptions {
  std::string in, out;
};

// "world.x3d.gz" -> (xml, gzip); false for an extension no encoding has.
bool targetOf(std::string path, Target& target, bool& gzip) {
  gzip = false;
  if (path.ends_with(".gz")) {
    gzip = true;
    path.resize(path.size() - 3);
  }
  auto is = [&](const char* ext) { return path.ends_with(ext); };
  if (is(".x3dz") || is(".x3dvz") || is(".wrz")) {
    gzip = true;
    path.pop_back();
  }
  if (is(".x3d"))
    target = Target::xml;
  else if (is(".x3dv"))
    target = Target::x3dClassic;
  else if (is(".wrl"))
    target = Target::classic;
  else
    return false;
  return true;
}

bool writeFile(const std::string& path, const std::string& text, bool gzip) {
  if (!gzip) {
    std::ofstream out(path, std::ios::binary);
    return static_cast<bool>(out.write(text.data(), static_cast<std::streamsize>(text.size())));
  }
  gzFile file = gzopen(path.c_str(), "wb9");
  if (!file) return false;
  const bool ok = text.empty() || gzwrite(file, text.data(), static_cast<unsigned>(text.size())) ==
                                      static_cast<int>(text.size());
  return gzclose(file) == Z_OK && ok;
}

// Returns 1 when IN has errors (nothing is written) or OUT cannot be written.
int convert(const ConvertOptions& options, const CLI::App& command) {
  Target target{};
  bool gzip = false;
  if (!targetOf(options.out, target, gzip))
    return usageError(
        command, "OUT " + options.out + ": wants .x3d, .x3dv or .wrl (with z or .gz for gzip)");
  ParseResult result = loadWorld(options.in);
  std::fputs(result.diagnostics.str().c_str(), stderr);
  if (!result.ok()) {
    std::fprintf(stderr, "%s: not converted: the world has errors\n", options.in.c_str());
    return 1;
  }
  Scene& scene = *result.scene;
  // A VRML97 world written as .x3dv becomes X3D 3.3, which reads its nodes alike.
  if (target == Target::x3dClassic && scene.header.encoding == WorldHeader::Encoding::vrml97) {
    scene.header.encoding = WorldHeader::Encoding::x3d;
    scene.header.version = "3.3";
  }
  const std::string text = target == Target::xml ? writeWorldXml(scene) : writeWorld(scene);
  if (!writeFile(options.out, text, gzip)) {
    std::fprintf(stderr, "cannot write %s\n", options.out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Subcommand addConvertCommand(CLI::App& top) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* app = top.add_subcommand(
      "convert", "rewrite a world in another encoding; exit 1 when it has errors");
  app->add_option("IN", options->in, "world file (.wrl, .x3dv, .x3d, gzipped or not)")->required();
  app->add_option("OUT", options->out,
                  "file to write: .x3d (X3D XML), .x3dv (X3D classic) or .wrl; z or .gz: gzip")
      ->required();
  return {app, [options, app] { return convert(*options, *app); }};
}

}  // namespace volscene
