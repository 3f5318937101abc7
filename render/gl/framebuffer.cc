#include "render/gl/framebuffer.h"

#include <glad/gl.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "render/gl/gl_objects.h"

namespace swan::render {
namespace {

struct FormatInfo {
  GLenum internal_format;
  GLenum pixel_format;
  GLenum pixel_type;
  int mat_type;
};

FormatInfo Info(AttachmentFormat format) {
  switch (format) {
    case AttachmentFormat::kR32Ui:
      return {GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, CV_32SC1};
    case AttachmentFormat::kR32F:
      return {GL_R32F, GL_RED, GL_FLOAT, CV_32FC1};
    case AttachmentFormat::kRg32F:
      return {GL_RG32F, GL_RG, GL_FLOAT, CV_32FC2};
    case AttachmentFormat::kRgba32F:
      return {GL_RGBA32F, GL_RGBA, GL_FLOAT, CV_32FC4};
  }
  return {GL_R32F, GL_RED, GL_FLOAT, CV_32FC1};
}

// Restores the framebuffer binding of the caller on scope exit.
class FramebufferBindingGuard {
 public:
  explicit FramebufferBindingGuard(const GladGLContext& gl) : gl_(gl) {
    gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_);
    gl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_);
  }
  ~FramebufferBindingGuard() {
    gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(draw_));
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_));
  }
  FramebufferBindingGuard(const FramebufferBindingGuard&) = delete;
  FramebufferBindingGuard& operator=(const FramebufferBindingGuard&) = delete;

 private:
  const GladGLContext& gl_;
  GLint draw_ = 0;
  GLint read_ = 0;
};

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

Framebuffer::Framebuffer(const GlContext& context, int width, int height,
                         std::vector<AttachmentFormat> extra)
    : context_(&context), width_(width), height_(height), extra_(std::move(extra)) {}

Expected<Framebuffer> Framebuffer::Create(const GlContext& context, int width, int height,
                                          const std::vector<AttachmentFormat>& extra) {
  const GladGLContext& gl = context.Gl();
  if (width < 1 || height < 1 || width > kMaxSidePx || height > kMaxSidePx) {
    return MakeError(ErrorCode::kInvalidArgument, "framebuffer size " + SizeText(width, height) +
                                                      " is invalid; each side must "
                                                      "be between 1 and " +
                                                      std::to_string(kMaxSidePx) + " pixels");
  }
  GLint max_texture = 0;
  GLint max_renderbuffer = 0;
  GLint max_attachments = 0;
  GLint max_draw_buffers = 0;
  gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  gl.GetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &max_attachments);
  gl.GetIntegerv(GL_MAX_DRAW_BUFFERS, &max_draw_buffers);
  const int max_side = std::min(max_texture, max_renderbuffer);
  if (width > max_side || height > max_side) {
    return MakeError(ErrorCode::kInvalidArgument, "framebuffer size " + SizeText(width, height) +
                                                      " exceeds this GL's limit of " +
                                                      std::to_string(max_side) +
                                                      " pixels per side");
  }
  const int attachments = 1 + static_cast<int>(extra.size());
  if (attachments > std::min(max_attachments, max_draw_buffers)) {
    return MakeError(ErrorCode::kUnavailable,
                     std::to_string(attachments) +
                         " colour attachments requested; this GL allows " +
                         std::to_string(std::min(max_attachments, max_draw_buffers)));
  }

  FramebufferBindingGuard guard(gl);
  Framebuffer fb(context, width, height, extra);
  gl.GenFramebuffers(1, &fb.framebuffer_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fb.framebuffer_);
  fb.textures_.resize(static_cast<std::size_t>(attachments), 0);
  gl.GenTextures(attachments, fb.textures_.data());
  for (int i = 0; i < attachments; ++i) {
    const FormatInfo info =
        i == 0 ? FormatInfo{GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, CV_8UC4} : Info(extra[i - 1]);
    gl.BindTexture(GL_TEXTURE_2D, fb.textures_[i]);
    gl.TexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(info.internal_format), width, height, 0,
                  info.pixel_format, info.pixel_type, nullptr);
    // Integer textures are incomplete with linear filtering; nearest suits every attachment.
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i),
                            GL_TEXTURE_2D, fb.textures_[i], 0);
  }
  gl.BindTexture(GL_TEXTURE_2D, 0);
  gl.GenRenderbuffers(1, &fb.depth_stencil_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, fb.depth_stencil_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
  gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                             fb.depth_stencil_);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04X", status);
    return MakeError(ErrorCode::kUnavailable, "the GL rejects a " + SizeText(width, height) +
                                                  " framebuffer with these attachments (status " +
                                                  code + ")");
  }
  if (auto ok = CheckGlError(gl, "creating a " + SizeText(width, height) + " framebuffer"); !ok) {
    return tl::unexpected(ok.error());
  }
  return fb;
}

Framebuffer::Framebuffer(Framebuffer&& other) noexcept
    : context_(other.context_),
      width_(other.width_),
      height_(other.height_),
      extra_(std::move(other.extra_)),
      framebuffer_(std::exchange(other.framebuffer_, 0)),
      depth_stencil_(std::exchange(other.depth_stencil_, 0)),
      textures_(std::move(other.textures_)),
      readback_(std::move(other.readback_)),
      converted_(std::move(other.converted_)),
      colour_(std::move(other.colour_)) {
  other.textures_.clear();
}

Framebuffer& Framebuffer::operator=(Framebuffer&& other) noexcept {
  if (this != &other) {
    Release();
    context_ = other.context_;
    width_ = other.width_;
    height_ = other.height_;
    extra_ = std::move(other.extra_);
    framebuffer_ = std::exchange(other.framebuffer_, 0);
    depth_stencil_ = std::exchange(other.depth_stencil_, 0);
    textures_ = std::move(other.textures_);
    other.textures_.clear();
    readback_ = std::move(other.readback_);
    converted_ = std::move(other.converted_);
    colour_ = std::move(other.colour_);
  }
  return *this;
}

Framebuffer::~Framebuffer() { Release(); }

void Framebuffer::Release() {
  const GladGLContext& gl = context_->Gl();
  if (framebuffer_ != 0) gl.DeleteFramebuffers(1, &framebuffer_);
  if (depth_stencil_ != 0) gl.DeleteRenderbuffers(1, &depth_stencil_);
  if (!textures_.empty()) {
    gl.DeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
  }
  framebuffer_ = 0;
  depth_stencil_ = 0;
  textures_.clear();
}

void Framebuffer::Bind() const {
  const GladGLContext& gl = context_->Gl();
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  std::vector<GLenum> buffers(textures_.size());
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    buffers[i] = GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i);
  }
  gl.DrawBuffers(static_cast<GLsizei>(buffers.size()), buffers.data());
  gl.Viewport(0, 0, width_, height_);
}

void Framebuffer::Clear(float red, float green, float blue, float alpha) const {
  const GladGLContext& gl = context_->Gl();
  Bind();
  const GLfloat colour[4] = {red, green, blue, alpha};
  gl.ClearBufferfv(GL_COLOR, 0, colour);
  for (int i = 0; i < ExtraCount(); ++i) {
    if (extra_[i] == AttachmentFormat::kR32Ui) {
      const GLuint zero[4] = {0, 0, 0, 0};
      gl.ClearBufferuiv(GL_COLOR, i + 1, zero);
    } else {
      const GLfloat zero[4] = {0.0F, 0.0F, 0.0F, 0.0F};
      gl.ClearBufferfv(GL_COLOR, i + 1, zero);
    }
  }
  gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0F, 0);
}

Expected<void> Framebuffer::ReadColourInto(cv::Mat& out, bool with_alpha) const {
  const GladGLContext& gl = context_->Gl();
  FramebufferBindingGuard guard(gl);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
  // GL_BGRA gives OpenCV's channel order directly. create() keeps the buffer when the size and
  // type are unchanged.
  readback_.create(height_, width_, CV_8UC4);
  gl.ReadPixels(0, 0, width_, height_, GL_BGRA, GL_UNSIGNED_BYTE, readback_.data);
  if (auto ok = CheckGlError(gl, "reading back the colour attachment"); !ok) return ok;
  if (with_alpha) {
    cv::flip(readback_, out, 0);
    return {};
  }
  // One whole-image conversion and one flip: converting row by row costs one OpenCV call per row,
  // which dominated at 2560x1440 (about 45 ms against 1 ms for the GL read itself).
  cv::cvtColor(readback_, converted_, cv::COLOR_BGRA2BGR);
  cv::flip(converted_, out, 0);
  return {};
}

Expected<cv::Mat> Framebuffer::ReadColour(bool with_alpha) const {
  // Hand the kept image out again only when nobody else refers to it.
  if (colour_.u != nullptr && colour_.u->refcount > 1) colour_.release();
  if (auto ok = ReadColourInto(colour_, with_alpha); !ok) return tl::unexpected(ok.error());
  return colour_;
}

Expected<cv::Mat> Framebuffer::ReadAttachment(int index) const {
  if (index < 0 || index >= ExtraCount()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "framebuffer has " + std::to_string(ExtraCount()) +
                         " extra attachments; index " + std::to_string(index) + " is out of range");
  }
  const GladGLContext& gl = context_->Gl();
  const FormatInfo info = Info(extra_[index]);
  FramebufferBindingGuard guard(gl);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT1 + static_cast<GLenum>(index));
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
  readback_.create(height_, width_, info.mat_type);
  gl.ReadPixels(0, 0, width_, height_, info.pixel_format, info.pixel_type, readback_.data);
  if (auto ok = CheckGlError(gl, "reading back an extra attachment"); !ok) {
    return tl::unexpected(ok.error());
  }
  cv::Mat out;
  cv::flip(readback_, out, 0);
  return out;
}

}  // namespace swan::render
