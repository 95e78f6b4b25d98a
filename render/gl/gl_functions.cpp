#include "render/gl/gl_functions.h"

namespace volscene::gl {

std::string Functions::load(void* (*getProcAddress)(const char* name)) {
#define VOLSCENE_GL_LOAD(type, name)                         \
  name = reinterpret_cast<type>(getProcAddress("gl" #name)); \
  if (name == nullptr) return "gl" #name;
  VOLSCENE_GL_FUNCTIONS(VOLSCENE_GL_LOAD)
#undef VOLSCENE_GL_LOAD
  return {};
}

}  // namespace volscene::gl
