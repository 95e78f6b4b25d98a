#pragma once

// Where a GL 4.5 core context comes from: an off-screen OSMesa context (llvmpipe, the
// default headless backend) or a GLFW window. The renderer draws into its own
// framebuffer object and only asks the platform for a current context, its entry points,
// the window's size and a buffer swap.

#include <glm/glm.hpp>
#include <memory>
#include <string>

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
  /// "OSMesa", "GLFW".
  virtual std::string name() const = 0;
};

/// An off-screen OSMesa context asking for GL 4.5 core; null (with an error) when refused.
std::unique_ptr<Platform> createOsMesaPlatform(int width, int height, Diagnostics& diagnostics);

/// True when volscene was built with GLFW.
bool glfwAvailable();

/// A GLFW window with a GL 4.5 core context, shown or hidden; null (with an error) when no
/// display or context can be had.
std::unique_ptr<Platform> createGlfwPlatform(int width, int height, bool visible,
                                             const std::string& title, Diagnostics& diagnostics);

}  // namespace volscene::gl
