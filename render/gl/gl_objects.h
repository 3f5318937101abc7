// Small RAII owners of GL objects and a shader-program builder, for code inside render/ that
// calls GL directly. Every object remembers the function table it was made with and deletes
// itself through it, so its GlContext must outlive it and be current when it dies.
//
// This header includes the generated <glad/gl.h>; keep it out of headers that Qt code includes.
#pragma once

#include <glad/gl.h>

#include <string>
#include <string_view>

#include "core/common/error.h"

namespace swan::render {

enum class GlObjectKind { kBuffer, kVertexArray, kTexture, kRenderbuffer, kFramebuffer, kProgram };

// One GL object name. Movable, not copyable; a default-constructed or moved-from object owns
// nothing (Id() == 0).
class GlObject {
 public:
  GlObject() = default;
  // Generates a new object of `kind` through `gl` (kProgram: glCreateProgram).
  GlObject(const GladGLContext& gl, GlObjectKind kind);
  ~GlObject();
  GlObject(GlObject&& other) noexcept;
  GlObject& operator=(GlObject&& other) noexcept;
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;

  [[nodiscard]] GLuint Id() const { return id_; }
  [[nodiscard]] explicit operator bool() const { return id_ != 0; }

 private:
  void Reset();

  const GladGLContext* gl_ = nullptr;
  GlObjectKind kind_ = GlObjectKind::kBuffer;
  GLuint id_ = 0;
};

// A linked vertex + fragment program (GLSL "#version 330 core").
class ShaderProgram {
 public:
  ShaderProgram() = default;
  // Compiles and links. kInternal (a bug in our shaders, or a driver that rejects valid GLSL)
  // with `name`, the failing stage and the driver's info log.
  static Expected<ShaderProgram> Build(const GladGLContext& gl, std::string_view name,
                                       std::string_view vertex_source,
                                       std::string_view fragment_source);

  [[nodiscard]] GLuint Id() const { return program_.Id(); }
  void Use() const { gl_->UseProgram(program_.Id()); }
  // The location of uniform `name`; -1 when the program has no active uniform of that name
  // (the GL then ignores writes to it).
  [[nodiscard]] GLint Uniform(const char* name) const {
    return gl_->GetUniformLocation(program_.Id(), name);
  }

 private:
  const GladGLContext* gl_ = nullptr;
  GlObject program_;
};

// kInternal naming `what` and the GL error code if glGetError reports one (clearing all
// pending errors); for checking a sequence of calls during development and in tests.
Expected<void> CheckGlError(const GladGLContext& gl, std::string_view what);

}  // namespace swan::render
