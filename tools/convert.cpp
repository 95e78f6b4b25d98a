// `volscene convert IN OUT`: reads a world in either encoding and writes it in the encoding
// OUT's extension names: .x3d (X3D XML), .x3dv (X3D classic), .wrl (VRML97, or X3D classic
// when the world uses X3D), each gzip-compressed when it ends in z or .gz.
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "parser/parser.h"
#include "parser/writer.h"
#include "tools/commands.h"

namespace volscene {
namespace {

enum class Target { classic, x3dClassic, xml };

// "world.x3d.gz" -> (xml, gzip).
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

}  // namespace

/// Runs `volscene convert IN OUT`; returns 1 when IN has errors (nothing is written) or OUT
/// cannot be written, 2 on bad usage.
int runConvert(int argc, char** argv) {
  Target target{};
  bool gzip = false;
  if (argc != 2 || !targetOf(argv[1], target, gzip)) {
    std::fprintf(stderr,
                 "usage: volscene convert IN OUT   (OUT: .x3d, .x3dv or .wrl, with z or .gz "
                 "for gzip)\n");
    return 2;
  }
  ParseResult result = loadWorld(argv[0]);
  std::fputs(result.diagnostics.str().c_str(), stderr);
  if (!result.ok()) {
    std::fprintf(stderr, "%s: not converted: the world has errors\n", argv[0]);
    return 1;
  }
  Scene& scene = *result.scene;
  // A VRML97 world written as .x3dv becomes X3D 3.3, which reads its nodes alike.
  if (target == Target::x3dClassic && scene.header.encoding == WorldHeader::Encoding::vrml97) {
    scene.header.encoding = WorldHeader::Encoding::x3d;
    scene.header.version = "3.3";
  }
  const std::string text = target == Target::xml ? writeWorldXml(scene) : writeWorld(scene);
  if (!writeFile(argv[1], text, gzip)) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}

}  // namespace volscene
