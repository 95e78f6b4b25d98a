#pragma once

// Every GL entry point the renderer calls, loaded through the current platform's
// getProcAddress into one table. Nothing links libGL or calls a gl* symbol directly, so
// OSMesa (which exports the same symbols as libGL) and GLFW/GLX can share one binary.

#include <GL/glcorearb.h>

#include <string>

namespace volscene::gl {

// clang-format off
#define VOLSCENE_GL_FUNCTIONS(X)                                   \
  X(PFNGLGETSTRINGPROC, GetString)                                 \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                             \
  X(PFNGLGETINTEGER64VPROC, GetInteger64v)                         \
  X(PFNGLGETERRORPROC, GetError)                                   \
  X(PFNGLENABLEPROC, Enable)                                       \
  X(PFNGLDISABLEPROC, Disable)                                     \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                 \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                 \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                 \
  X(PFNGLCOLORMASKPROC, ColorMask)                                 \
  X(PFNGLCULLFACEPROC, CullFace)                                   \
  X(PFNGLVIEWPORTPROC, Viewport)                                   \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                             \
  X(PFNGLFINISHPROC, Finish)                                       \
  X(PFNGLPOINTSIZEPROC, PointSize)                                 \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                               \
  X(PFNGLCOPYIMAGESUBDATAPROC, CopyImageSubData)                   \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                           \
  X(PFNGLREADPIXELSPROC, ReadPixels)                               \
  X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)                         \
  X(PFNGLCREATEBUFFERSPROC, CreateBuffers)                         \
  X(PFNGLNAMEDBUFFERDATAPROC, NamedBufferData)                     \
  X(PFNGLNAMEDBUFFERSUBDATAPROC, NamedBufferSubData)               \
  X(PFNGLGETNAMEDBUFFERSUBDATAPROC, GetNamedBufferSubData)         \
  X(PFNGLCLEARNAMEDBUFFERDATAPROC, ClearNamedBufferData)           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                         \
  X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                       \
  X(PFNGLCREATEVERTEXARRAYSPROC, CreateVertexArrays)               \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)               \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                     \
  X(PFNGLVERTEXARRAYVERTEXBUFFERPROC, VertexArrayVertexBuffer)     \
  X(PFNGLVERTEXARRAYELEMENTBUFFERPROC, VertexArrayElementBuffer)   \
  X(PFNGLVERTEXARRAYATTRIBFORMATPROC, VertexArrayAttribFormat)     \
  X(PFNGLVERTEXARRAYATTRIBBINDINGPROC, VertexArrayAttribBinding)   \
  X(PFNGLENABLEVERTEXARRAYATTRIBPROC, EnableVertexArrayAttrib)     \
  X(PFNGLDISABLEVERTEXARRAYATTRIBPROC, DisableVertexArrayAttrib)   \
  X(PFNGLVERTEXATTRIB4FPROC, VertexAttrib4f)                       \
  X(PFNGLCREATETEXTURESPROC, CreateTextures)                       \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                       \
  X(PFNGLTEXTURESTORAGE1DPROC, TextureStorage1D)                   \
  X(PFNGLTEXTURESTORAGE2DPROC, TextureStorage2D)                   \
  X(PFNGLTEXTURESTORAGE3DPROC, TextureStorage3D)                   \
  X(PFNGLTEXTURESUBIMAGE1DPROC, TextureSubImage1D)                 \
  X(PFNGLTEXTURESUBIMAGE2DPROC, TextureSubImage2D)                 \
  X(PFNGLTEXTURESUBIMAGE3DPROC, TextureSubImage3D)                 \
  X(PFNGLTEXTUREPARAMETERIPROC, TextureParameteri)                 \
  X(PFNGLBINDTEXTUREUNITPROC, BindTextureUnit)                     \
  X(PFNGLBINDIMAGETEXTUREPROC, BindImageTexture)                   \
  X(PFNGLCLEARTEXIMAGEPROC, ClearTexImage)                         \
  X(PFNGLCREATEFRAMEBUFFERSPROC, CreateFramebuffers)               \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)               \
  X(PFNGLNAMEDFRAMEBUFFERTEXTUREPROC, NamedFramebufferTexture)     \
  X(PFNGLNAMEDFRAMEBUFFERDRAWBUFFERSPROC, NamedFramebufferDrawBuffers) \
  X(PFNGLNAMEDFRAMEBUFFERREADBUFFERPROC, NamedFramebufferReadBuffer) \
  X(PFNGLCHECKNAMEDFRAMEBUFFERSTATUSPROC, CheckNamedFramebufferStatus) \
  X(PFNGLCLEARNAMEDFRAMEBUFFERFVPROC, ClearNamedFramebufferfv)     \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                     \
  X(PFNGLBLITNAMEDFRAMEBUFFERPROC, BlitNamedFramebuffer)           \
  X(PFNGLCREATESHADERPROC, CreateShader)                           \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                           \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                         \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                             \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                   \
  X(PFNGLDELETESHADERPROC, DeleteShader)                           \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                         \
  X(PFNGLATTACHSHADERPROC, AttachShader)                           \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                             \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                           \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                 \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                         \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                               \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)               \
  X(PFNGLPROGRAMUNIFORM1IPROC, ProgramUniform1i)                   \
  X(PFNGLPROGRAMUNIFORM1IVPROC, ProgramUniform1iv)                 \
  X(PFNGLPROGRAMUNIFORM4IPROC, ProgramUniform4i)                   \
  X(PFNGLPROGRAMUNIFORM1UIPROC, ProgramUniform1ui)                 \
  X(PFNGLPROGRAMUNIFORM1FVPROC, ProgramUniform1fv)                 \
  X(PFNGLPROGRAMUNIFORM1FPROC, ProgramUniform1f)                   \
  X(PFNGLPROGRAMUNIFORM2FPROC, ProgramUniform2f)                   \
  X(PFNGLPROGRAMUNIFORM3FPROC, ProgramUniform3f)                   \
  X(PFNGLPROGRAMUNIFORM4FPROC, ProgramUniform4f)                   \
  X(PFNGLPROGRAMUNIFORM3FVPROC, ProgramUniform3fv)                 \
  X(PFNGLPROGRAMUNIFORMMATRIX3FVPROC, ProgramUniformMatrix3fv)     \
  X(PFNGLPROGRAMUNIFORMMATRIX4FVPROC, ProgramUniformMatrix4fv)
// clang-format on

/// The loaded GL entry points of one context.
struct Functions {
#define VOLSCENE_GL_MEMBER(type, name) type name = nullptr;
  VOLSCENE_GL_FUNCTIONS(VOLSCENE_GL_MEMBER)
#undef VOLSCENE_GL_MEMBER

  /// Loads every entry point through `getProcAddress`; returns the first missing name,
  /// or an empty string when all were found.
  std::string load(void* (*getProcAddress)(const char* name));
};

}  // namespace volscene::gl
