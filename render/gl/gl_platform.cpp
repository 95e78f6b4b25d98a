#include "render/gl/gl_platform.h"

namespace volscene::gl {

std::string_view headlessPlatformName(HeadlessPlatform platform) {
  return platform == HeadlessPlatform::egl ? "egl" : "osmesa";
}

std::optional<HeadlessPlatform> headlessPlatformFromName(std::string_view name) {
  for (HeadlessPlatform platform : {HeadlessPlatform::osmesa, HeadlessPlatform::egl})
    if (name == headlessPlatformName(platform)) return platform;
  return std::nullopt;
}

std::unique_ptr<Platform> createHeadlessPlatform(HeadlessPlatform kind, int width, int height,
                                                 Diagnostics& diagnostics) {
  return kind == HeadlessPlatform::egl ? createEglPlatform(width, height, diagnostics)
                                       : createOsMesaPlatform(width, height, diagnostics);
}

bool checkHeadlessSize(const std::string& platform, int width, int height,
                       Diagnostics& diagnostics) {
  if (width > 0 && height > 0 && width <= 16384 && height <= 16384) return true;
  diagnostics.error({}, platform + ": image size " + std::to_string(width) + "x" +
                            std::to_string(height) + " is out of range (1..16384)");
  return false;
}

}  // namespace volscene::gl
