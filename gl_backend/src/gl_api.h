// GL entry points of the backend, loaded through OSMesaGetProcAddress. libOSMesa exports most
// GL functions, but not all (glClipControl is missing from its dynamic symbol table in Mesa
// 22.3), so every function is fetched the same way rather than mixing linkage styles.
#pragma once

#include <GL/osmesa.h>

namespace synmov::gl {

// X(function pointer type, member name, GL name). GL 1.x functions have no PFN typedef in
// Mesa's gl.h, so their type is taken from the prototype gl.h declares.
#define SYNMOV_GL_FUNCTIONS(X)                                                            \
  X(decltype(&::glGetString), GetString, glGetString)                                     \
  X(decltype(&::glGetError), GetError, glGetError)                                        \
  X(decltype(&::glGetIntegerv), GetIntegerv, glGetIntegerv)                               \
  X(decltype(&::glEnable), Enable, glEnable)                                              \
  X(decltype(&::glDisable), Disable, glDisable)                                           \
  X(decltype(&::glViewport), Viewport, glViewport)                                        \
  X(decltype(&::glDepthFunc), DepthFunc, glDepthFunc)                                     \
  X(decltype(&::glDepthMask), DepthMask, glDepthMask)                                     \
  X(decltype(&::glDepthRange), DepthRange, glDepthRange)                                  \
  X(decltype(&::glColorMask), ColorMask, glColorMask)                                     \
  X(decltype(&::glStencilFunc), StencilFunc, glStencilFunc)                               \
  X(decltype(&::glStencilOp), StencilOp, glStencilOp)                                     \
  X(decltype(&::glStencilMask), StencilMask, glStencilMask)                               \
  X(PFNGLSTENCILOPSEPARATEPROC, StencilOpSeparate, glStencilOpSeparate)                   \
  X(decltype(&::glLogicOp), LogicOp, glLogicOp)                                           \
  X(PFNGLCLEARBUFFERIVPROC, ClearBufferiv, glClearBufferiv)                               \
  X(PFNGLCLIPCONTROLPROC, ClipControl, glClipControl)                                     \
  X(decltype(&::glPixelStorei), PixelStorei, glPixelStorei)                               \
  X(decltype(&::glReadPixels), ReadPixels, glReadPixels)                                  \
  X(decltype(&::glReadBuffer), ReadBuffer, glReadBuffer)                                  \
  X(decltype(&::glFinish), Finish, glFinish)                                              \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers, glGenFramebuffers)                         \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers, glDeleteFramebuffers)                \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer, glBindFramebuffer)                         \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus, glCheckFramebufferStatus)    \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers, glGenRenderbuffers)                      \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers, glDeleteRenderbuffers)             \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer, glBindRenderbuffer)                      \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage, glRenderbufferStorage)             \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer, glFramebufferRenderbuffer) \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers, glDrawBuffers)                                     \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv, glClearBufferfv)                               \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv, glClearBufferuiv)                            \
  X(PFNGLCLEARBUFFERFIPROC, ClearBufferfi, glClearBufferfi)                               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays, glGenVertexArrays)                         \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays, glDeleteVertexArrays)                \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray, glBindVertexArray)                         \
  X(PFNGLGENBUFFERSPROC, GenBuffers, glGenBuffers)                                        \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers, glDeleteBuffers)                               \
  X(PFNGLBINDBUFFERPROC, BindBuffer, glBindBuffer)                                        \
  X(PFNGLBINDBUFFERBASEPROC, BindBufferBase, glBindBufferBase)                            \
  X(PFNGLBUFFERDATAPROC, BufferData, glBufferData)                                        \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray, glEnableVertexAttribArray) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer, glVertexAttribPointer)             \
  X(decltype(&::glDrawElements), DrawElements, glDrawElements)                            \
  X(PFNGLCREATESHADERPROC, CreateShader, glCreateShader)                                  \
  X(PFNGLDELETESHADERPROC, DeleteShader, glDeleteShader)                                  \
  X(PFNGLSHADERSOURCEPROC, ShaderSource, glShaderSource)                                  \
  X(PFNGLCOMPILESHADERPROC, CompileShader, glCompileShader)                               \
  X(PFNGLGETSHADERIVPROC, GetShaderiv, glGetShaderiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog, glGetShaderInfoLog)                      \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram, glCreateProgram)                               \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram, glDeleteProgram)                               \
  X(PFNGLATTACHSHADERPROC, AttachShader, glAttachShader)                                  \
  X(PFNGLLINKPROGRAMPROC, LinkProgram, glLinkProgram)                                     \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv, glGetProgramiv)                                  \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog, glGetProgramInfoLog)                   \
  X(PFNGLUSEPROGRAMPROC, UseProgram, glUseProgram)                                        \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation, glGetUniformLocation)                \
  X(PFNGLUNIFORM1IPROC, Uniform1i, glUniform1i)                                           \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui, glUniform1ui)                                        \
  X(PFNGLUNIFORM2UIPROC, Uniform2ui, glUniform2ui)                                        \
  X(PFNGLUNIFORM2IPROC, Uniform2i, glUniform2i)                                           \
  X(PFNGLUNIFORM3FPROC, Uniform3f, glUniform3f)                                           \
  X(PFNGLUNIFORM1FVPROC, Uniform1fv, glUniform1fv)                                        \
  X(PFNGLTEXBUFFERPROC, TexBuffer, glTexBuffer)                                           \
  X(decltype(&::glGenTextures), GenTextures, glGenTextures)                               \
  X(decltype(&::glDeleteTextures), DeleteTextures, glDeleteTextures)                      \
  X(decltype(&::glBindTexture), BindTexture, glBindTexture)                               \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture, glActiveTexture)                               \
  X(decltype(&::glTexImage2D), TexImage2D, glTexImage2D)                                  \
  X(decltype(&::glTexParameteri), TexParameteri, glTexParameteri)

/// The loaded entry points; every member is non-null after load().
struct Api {
#define SYNMOV_GL_MEMBER(type, member, name) type member = nullptr;
  SYNMOV_GL_FUNCTIONS(SYNMOV_GL_MEMBER)
#undef SYNMOV_GL_MEMBER

  /// Loads every entry point; needs a current context. Throws Error naming a missing one.
  void load();
};

}  // namespace synmov::gl
