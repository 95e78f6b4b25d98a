#include "render/gl/gl_platform.h"

#ifdef VOLSCENE_HAVE_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <array>
#include <vector>

namespace volscene::gl {
namespace {

// Displays stay initialised for the process's lifetime, as OSMesa's state does: EGL counts
// no references, so one eglTerminate would end a display for every other context on it
// (the same device's display is one handle), and it unloads the driver.

std::string errorText() {
  static constexpr std::array<const char*, 15> names = {
      "EGL_SUCCESS",       "EGL_NOT_INITIALIZED",     "EGL_BAD_ACCESS",
      "EGL_BAD_ALLOC",     "EGL_BAD_ATTRIBUTE",       "EGL_BAD_CONFIG",
      "EGL_BAD_CONTEXT",   "EGL_BAD_CURRENT_SURFACE", "EGL_BAD_DISPLAY",
      "EGL_BAD_MATCH",     "EGL_BAD_NATIVE_PIXMAP",   "EGL_BAD_NATIVE_WINDOW",
      "EGL_BAD_PARAMETER", "EGL_BAD_SURFACE",         "EGL_CONTEXT_LOST"};
  EGLint code = eglGetError();
  if (code >= EGL_SUCCESS && code - EGL_SUCCESS < static_cast<EGLint>(names.size()))
    return names[static_cast<size_t>(code - EGL_SUCCESS)];
  return "EGL error " + std::to_string(code);
}

bool hasExtension(const char* list, std::string_view name) {
  std::string_view rest = list ? list : "";
  while (!rest.empty()) {
    size_t end = rest.find(' ');
    if (rest.substr(0, end) == name) return true;
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return false;
}

void* eglProc(const char* name) {
  return reinterpret_cast<void*>(eglGetProcAddress(name));
}

class EglPlatform final : public Platform {
 public:
  EglPlatform(EGLDisplay display, EGLContext context, int width, int height)
      : display_(display), context_(context), size_(width, height) {}
  ~EglPlatform() override {
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  EglPlatform(const EglPlatform&) = delete;
  EglPlatform& operator=(const EglPlatform&) = delete;

  // The bound API is per thread, and the current context is looked up under it.
  bool makeCurrent() override {
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return false;
    if (eglGetCurrentContext() == context_) return true;
    return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
  }
  // There is no default framebuffer (the renderer draws into its own): only the size
  // the renderer's targets take is kept.
  glm::ivec2 framebufferSize() const override { return size_; }
  bool resize(int width, int height) override {
    size_ = {width, height};
    return makeCurrent();
  }
  ProcAddressFn procAddress() const override { return eglProc; }
  void swapBuffers() override {}
  std::string name() const override { return "EGL"; }

 private:
  EGLDisplay display_;
  EGLContext context_;
  glm::ivec2 size_;
};

// A display to try, and what to call it in errors.
struct Candidate {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string what;
};

// The devices of EGL_EXT_platform_device, hardware ones first (Mesa marks its llvmpipe
// device EGL_MESA_device_software), then Mesa's surfaceless platform.
std::vector<Candidate> candidates(const char* clientExtensions) {
  std::vector<Candidate> hardware, software;
  auto queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  EGLint count = 0;
  std::array<EGLDeviceEXT, 16> devices{};
  if (hasExtension(clientExtensions, "EGL_EXT_platform_device") && queryDevices &&
      queryDeviceString &&
      queryDevices(static_cast<EGLint>(devices.size()), devices.data(), &count) == EGL_TRUE) {
    for (EGLint i = 0; i < count; ++i) {
      EGLDeviceEXT device = devices[static_cast<size_t>(i)];
      const char* extensions = queryDeviceString(device, EGL_EXTENSIONS);
      bool isSoftware = hasExtension(extensions, "EGL_MESA_device_software");
      std::string what = "device " + std::to_string(i);
      if (hasExtension(extensions, "EGL_EXT_device_drm"))
        if (const char* file = queryDeviceString(device, EGL_DRM_DEVICE_FILE_EXT))
          what += std::string(" (") + file + ")";
      if (isSoftware) what += " (software)";
      EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
      (isSoftware ? software : hardware).push_back({display, what});
    }
  }
  hardware.insert(hardware.end(), software.begin(), software.end());
  if (hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless"))
    hardware.push_back(
        {eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
         "Mesa surfaceless"});
  return hardware;
}

// A current GL 4.5 core context on `display`, or why there is none.
EGLContext openContext(EGLDisplay display, std::string& why) {
  if (display == EGL_NO_DISPLAY) {
    why = "no display (" + errorText() + ")";
    return EGL_NO_CONTEXT;
  }
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    why = "eglInitialize failed (" + errorText() + ")";
    return EGL_NO_CONTEXT;
  }
  auto fail = [&](std::string reason) {
    why = std::move(reason);
    return EGL_NO_CONTEXT;
  };
  if (major * 10 + minor < 15)
    return fail("EGL " + std::to_string(major) + "." + std::to_string(minor) + ", 1.5 is needed");
  if (!hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context"))
    return fail("no EGL_KHR_surfaceless_context");
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE)
    return fail("no desktop OpenGL (" + errorText() + ")");
  // No surface is drawn to, so any config that renders OpenGL will do.
  const EGLint configAttributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0,
                                     EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (eglChooseConfig(display, configAttributes, &config, 1, &configs) != EGL_TRUE || configs < 1)
    return fail("no OpenGL config");
  const EGLint contextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                      4,
                                      EGL_CONTEXT_MINOR_VERSION,
                                      5,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttributes);
  if (context == EGL_NO_CONTEXT) return fail("no OpenGL 4.5 core context (" + errorText() + ")");
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
    std::string reason = "the context could not be made current (" + errorText() + ")";
    eglDestroyContext(display, context);
    return fail(reason);
  }
  return context;
}

}  // namespace

bool eglAvailable() {
  return true;
}

std::unique_ptr<Platform> createEglPlatform(int width, int height, Diagnostics& diagnostics) {
  if (!checkHeadlessSize("EGL", width, height, diagnostics)) return nullptr;
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (clientExtensions == nullptr) {
    diagnostics.error({}, "EGL: libEGL has no client extensions (" + errorText() +
                              "), so no display without a window can be had");
    return nullptr;
  }
  std::string refusals;
  for (const Candidate& candidate : candidates(clientExtensions)) {
    std::string why;
    EGLContext context = openContext(candidate.display, why);
    if (context != EGL_NO_CONTEXT) {
      // A GPU that refused and llvmpipe in its place would otherwise go unseen.
      if (!refusals.empty())
        diagnostics.warning({}, "EGL: " + refusals + "; using " + candidate.what);
      return std::make_unique<EglPlatform>(candidate.display, context, width, height);
    }
    refusals += (refusals.empty() ? "" : "; ") + candidate.what + ": " + why;
  }
  diagnostics.error(
      {}, "EGL: no OpenGL 4.5 core context could be created (" +
              (refusals.empty() ? std::string("neither EGL_EXT_platform_device nor "
                                              "EGL_MESA_platform_surfaceless offers a display")
                                : refusals) +
              ")");
  return nullptr;
}

}  // namespace volscene::gl
#else

namespace volscene::gl {

bool eglAvailable() {
  return false;
}

std::unique_ptr<Platform> createEglPlatform(int, int, Diagnostics& diagnostics) {
  diagnostics.error({}, "EGL: volscene was built without EGL (libegl-dev)");
  return nullptr;
}

}  // namespace volscene::gl
#endif
