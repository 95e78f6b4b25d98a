#include <GL/osmesa.h>

#include <cstdint>
#include <vector>

#include "render/gl/gl_platform.h"

namespace volscene::gl {
namespace {

void* osMesaProc(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

class OsMesaPlatform final : public Platform {
 public:
  OsMesaPlatform(OSMesaContext context, int width, int height)
      : context_(context),
        size_(width, height),
        buffer_(static_cast<size_t>(width) * static_cast<size_t>(height)) {}
  ~OsMesaPlatform() override { OSMesaDestroyContext(context_); }
  OsMesaPlatform(const OsMesaPlatform&) = delete;
  OsMesaPlatform& operator=(const OsMesaPlatform&) = delete;

  bool makeCurrent() override {
    return OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, size_.x, size_.y) ==
           GL_TRUE;
  }
  glm::ivec2 framebufferSize() const override { return size_; }
  bool resize(int width, int height) override {
    size_ = {width, height};
    buffer_.assign(static_cast<size_t>(width) * static_cast<size_t>(height), 0u);
    return makeCurrent();
  }
  ProcAddressFn procAddress() const override { return osMesaProc; }
  void swapBuffers() override {}
  std::string name() const override { return "OSMesa"; }

 private:
  OSMesaContext context_;
  glm::ivec2 size_;
  std::vector<uint32_t> buffer_;  // RGBA8 pixels of the default framebuffer
};

}  // namespace

std::unique_ptr<Platform> createOsMesaPlatform(int width, int height, Diagnostics& diagnostics) {
  if (!checkHeadlessSize("OSMesa", width, height, diagnostics)) return nullptr;
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            24,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            4,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            5,
                            0};
  OSMesaContext context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (context == nullptr) {
    diagnostics.error({}, "OSMesa: no OpenGL 4.5 core context could be created");
    return nullptr;
  }
  auto platform = std::make_unique<OsMesaPlatform>(context, width, height);
  if (!platform->makeCurrent()) {
    diagnostics.error({}, "OSMesa: the context could not be made current");
    return nullptr;
  }
  return platform;
}

}  // namespace volscene::gl
