#include "render/gl/gl_platform.h"

#ifdef VOLSCENE_HAVE_GLFW
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <mutex>
#include <utility>

namespace volscene::gl {
namespace {

// GLFW's error callback has no user pointer, so the last message is kept here and
// reported by whichever call failed.
std::mutex errorMutex;
std::string lastError;
int windowCount = 0;

void recordError(int code, const char* description) {
  std::lock_guard lock(errorMutex);
  lastError = "GLFW error " + std::to_string(code) + ": " + description;
}

std::string takeError() {
  std::lock_guard lock(errorMutex);
  return std::exchange(lastError, {});
}

void* glfwProc(const char* name) {
  return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

class GlfwPlatform final : public Platform {
 public:
  explicit GlfwPlatform(GLFWwindow* window) : window_(window) {}
  ~GlfwPlatform() override {
    glfwDestroyWindow(window_);
    if (--windowCount == 0) glfwTerminate();
  }
  GlfwPlatform(const GlfwPlatform&) = delete;
  GlfwPlatform& operator=(const GlfwPlatform&) = delete;

  bool makeCurrent() override {
    glfwMakeContextCurrent(window_);
    return glfwGetCurrentContext() == window_;
  }
  glm::ivec2 framebufferSize() const override {
    glm::ivec2 size(0);
    glfwGetFramebufferSize(window_, &size.x, &size.y);
    return size;
  }
  bool resize(int width, int height) override {
    glfwSetWindowSize(window_, width, height);
    return true;
  }
  ProcAddressFn procAddress() const override { return glfwProc; }
  void swapBuffers() override {
    glfwSwapBuffers(window_);
    glfwPollEvents();
  }
  std::string name() const override { return "GLFW"; }

 private:
  GLFWwindow* window_;
};

}  // namespace

bool glfwAvailable() {
  return true;
}

std::unique_ptr<Platform> createGlfwPlatform(int width, int height, bool visible,
                                             const std::string& title, Diagnostics& diagnostics) {
  glfwSetErrorCallback(recordError);
  if (windowCount == 0 && glfwInit() != GLFW_TRUE) {
    diagnostics.error({}, "GLFW: initialisation failed (" + takeError() + ")");
    return nullptr;
  }
  ++windowCount;
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    diagnostics.error({}, "GLFW: no window with an OpenGL 4.5 core context (" + takeError() + ")");
    if (--windowCount == 0) glfwTerminate();
    return nullptr;
  }
  auto platform = std::make_unique<GlfwPlatform>(window);
  platform->makeCurrent();
  return platform;
}

}  // namespace volscene::gl
#else

namespace volscene::gl {

bool glfwAvailable() {
  return false;
}

std::unique_ptr<Platform> createGlfwPlatform(int, int, bool, const std::string&,
                                             Diagnostics& diagnostics) {
  diagnostics.error({}, "GLFW: volscene was built without GLFW (libglfw3-dev)");
  return nullptr;
}

}  // namespace volscene::gl
#endif
