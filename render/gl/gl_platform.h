#pragma once

// Where a GL 4.5 core context comes from: an off-screen OSMesa context (llvmpipe, the
// default headless backend), an off-screen EGL context (a GPU without a display, or
// Mesa's llvmpipe) or a GLFW window. The renderer draws into its own framebuffer object
// and only asks the platform for a current context, its entry points, the window's size
// and a buffer swap.

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "parser/diagnostics.h"

namespace volscene::gl {

/// Looks up one GL entry point by name in the platform's current context.
using ProcAddressFn = void* (*)(const char* name);

/// A GL context and the surface it draws to.
class Platform {
 public:
  virtual ~Platform() = default;
  /// Makes the context current on this thread; false when the platform refuses.
  virtual bool makeCurrent() = 0;
  /// Pixels of the default framebuffer (the window or the off-screen buffer).
  virtual glm::ivec2 framebufferSize() const = 0;
  /// Resizes the default framebuffer; false when that failed.
  virtual bool resize(int width, int height) = 0;
  /// The entry point loader for this context.
  virtual ProcAddressFn procAddress() const = 0;
  /// Shows the default framebuffer (a no-op off screen).
  virtual void swapBuffers() = 0;
  /// "OSMesa", "EGL", "GLFW".
  virtual std::string name() const = 0;
};

/// The off-screen platforms a headless renderer can run on.
enum class HeadlessPlatform : uint8_t { osmesa, egl };

/// "osmesa", "egl".
std::string_view headlessPlatformName(HeadlessPlatform platform);
std::optional<HeadlessPlatform> headlessPlatformFromName(std::string_view name);

/// The off-screen platform `kind`; null (with an error) when refused.
std::unique_ptr<Platform> createHeadlessPlatform(HeadlessPlatform kind, int width, int height,
                                                 Diagnostics& diagnostics);

/// True when width x height is an off-screen size (1..16384 each); else an error naming
/// `platform`.
bool checkHeadlessSize(const std::string& platform, int width, int height,
                       Diagnostics& diagnostics);

/// An off-screen OSMesa context asking for GL 4.5 core; null (with an error) when refused.
std::unique_ptr<Platform> createOsMesaPlatform(int width, int height, Diagnostics& diagnostics);

/// True when volscene was built with EGL.
bool eglAvailable();

/// An off-screen EGL 1.5 context asking for GL 4.5 core, without a surface: on a hardware
/// device of EGL_EXT_platform_device where there is one, else a software device, else
/// Mesa's surfaceless platform. Null (with an error saying what each one refused) when
/// none gives a context.
std::unique_ptr<Platform> createEglPlatform(int width, int height, Diagnostics& diagnostics);

/// True when volscene was built with GLFW.
bool glfwAvailable();

/// A GLFW window with a GL 4.5 core context, shown or hidden; null (with an error) when no
/// display or context can be had.
std::unique_ptr<Platform> createGlfwPlatform(int width, int height, bool visible,
                                             const std::string& title, Diagnostics& diagnostics);

}  // namespace volscene::gl
