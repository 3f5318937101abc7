#include "render/gl/gl_objects.h"

#include <cstdio>
#include <utility>
#include <vector>

namespace swan::render {
namespace {

std::string InfoLog(const GladGLContext& gl, GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) {
    gl.GetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  } else {
    gl.GetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  }
  if (length <= 1) return "(no info log)";
  std::vector<char> log(static_cast<std::size_t>(length));
  if (is_program) {
    gl.GetProgramInfoLog(object, length, nullptr, log.data());
  } else {
    gl.GetShaderInfoLog(object, length, nullptr, log.data());
  }
  return std::string(log.data());
}

// A compiled shader, deleted at scope exit (the program keeps what it linked).
struct ShaderStage {
  const GladGLContext& gl;
  GLuint id;
  ~ShaderStage() { gl.DeleteShader(id); }
};

}  // namespace

GlObject::GlObject(const GladGLContext& gl, GlObjectKind kind) : gl_(&gl), kind_(kind) {
  switch (kind) {
    case GlObjectKind::kBuffer:
      gl.GenBuffers(1, &id_);
      break;
    case GlObjectKind::kVertexArray:
      gl.GenVertexArrays(1, &id_);
      break;
    case GlObjectKind::kTexture:
      gl.GenTextures(1, &id_);
      break;
    case GlObjectKind::kRenderbuffer:
      gl.GenRenderbuffers(1, &id_);
      break;
    case GlObjectKind::kFramebuffer:
      gl.GenFramebuffers(1, &id_);
      break;
    case GlObjectKind::kProgram:
      id_ = gl.CreateProgram();
      break;
  }
}

GlObject::~GlObject() { Reset(); }

GlObject::GlObject(GlObject&& other) noexcept
    : gl_(other.gl_), kind_(other.kind_), id_(std::exchange(other.id_, 0)) {}

GlObject& GlObject::operator=(GlObject&& other) noexcept {
  if (this != &other) {
    Reset();
    gl_ = other.gl_;
    kind_ = other.kind_;
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

void GlObject::Reset() {
  if (id_ == 0) return;
  switch (kind_) {
    case GlObjectKind::kBuffer:
      gl_->DeleteBuffers(1, &id_);
      break;
    case GlObjectKind::kVertexArray:
      gl_->DeleteVertexArrays(1, &id_);
      break;
    case GlObjectKind::kTexture:
      gl_->DeleteTextures(1, &id_);
      break;
    case GlObjectKind::kRenderbuffer:
      gl_->DeleteRenderbuffers(1, &id_);
      break;
    case GlObjectKind::kFramebuffer:
      gl_->DeleteFramebuffers(1, &id_);
      break;
    case GlObjectKind::kProgram:
      gl_->DeleteProgram(id_);
      break;
  }
  id_ = 0;
}

Expected<ShaderProgram> ShaderProgram::Build(const GladGLContext& gl, std::string_view name,
                                             std::string_view vertex_source,
                                             std::string_view fragment_source) {
  auto compile = [&](GLenum type, std::string_view source) -> Expected<GLuint> {
    const GLuint shader = gl.CreateShader(type);
    const GLchar* text = source.data();
    const auto length = static_cast<GLint>(source.size());
    gl.ShaderSource(shader, 1, &text, &length);
    gl.CompileShader(shader);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      const std::string log = InfoLog(gl, shader, false);
      gl.DeleteShader(shader);
      return MakeError(ErrorCode::kInternal,
                       "shader program \"" + std::string(name) + "\": the " +
                           (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                           " shader does not compile: " + log);
    }
    return shader;
  };
  auto vertex = compile(GL_VERTEX_SHADER, vertex_source);
  if (!vertex) return tl::unexpected(vertex.error());
  ShaderStage vertex_stage{gl, *vertex};
  auto fragment = compile(GL_FRAGMENT_SHADER, fragment_source);
  if (!fragment) return tl::unexpected(fragment.error());
  ShaderStage fragment_stage{gl, *fragment};

  ShaderProgram program;
  program.gl_ = &gl;
  program.program_ = GlObject(gl, GlObjectKind::kProgram);
  const GLuint id = program.program_.Id();
  gl.AttachShader(id, vertex_stage.id);
  gl.AttachShader(id, fragment_stage.id);
  gl.LinkProgram(id);
  gl.DetachShader(id, vertex_stage.id);
  gl.DetachShader(id, fragment_stage.id);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(id, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    return MakeError(ErrorCode::kInternal, "shader program \"" + std::string(name) +
                                               "\" does not link: " + InfoLog(gl, id, true));
  }
  return program;
}

Expected<void> CheckGlError(const GladGLContext& gl, std::string_view what) {
  GLenum first = GL_NO_ERROR;
  // Bounded: a lost context may report GL_CONTEXT_LOST forever.
  constexpr int kMaxPendingErrors = 32;
  for (int i = 0; i < kMaxPendingErrors; ++i) {
    const GLenum error = gl.GetError();
    if (error == GL_NO_ERROR) break;
    if (first == GL_NO_ERROR) first = error;
  }
  if (first == GL_NO_ERROR) return {};
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04X", first);
  return MakeError(ErrorCode::kInternal,
                   std::string(what) + " raised GL error " + code + " (a bug: please report it)");
}

}  // namespace swan::render
