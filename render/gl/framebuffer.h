// An off-screen render target: a framebuffer object with an RGBA8 colour texture (attachment 0),
// optional extra colour attachments for ground-truth maps (integer ids, float surface
// coordinates) and a 24-bit depth + 8-bit stencil renderbuffer.
//
// Images read back are top-left origin (row 0 is the top of the picture), the orientation of
// cv::Mat and of every image file, although GL's rows start at the bottom.
//
// The GlContext it was created with must be current whenever a Framebuffer is bound, read or
// destroyed, and must outlive it. Reading back reuses buffers the framebuffer keeps, so one
// Framebuffer must not be read from two threads at once (GL allows one current thread anyway).
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/common/error.h"
#include "render/gl/gl_context.h"

namespace swan::render {

// Formats of the extra colour attachments, and what Framebuffer::ReadAttachment returns for them.
enum class AttachmentFormat {
  kR32Ui,    // one 32-bit unsigned integer (ids); read back as CV_32SC1 (values below 2^31)
  kR32F,     // one float; CV_32FC1
  kRg32F,    // two floats; CV_32FC2
  kRgba32F,  // four floats; CV_32FC4
};

class Framebuffer {
 public:
  // Largest side this class accepts (the GL's own limit may be lower and is checked too).
  static constexpr int kMaxSidePx = 16384;

  // A width x height target with colour attachment 0 (RGBA8) followed by one colour attachment
  // per entry of `extra` (GL_COLOR_ATTACHMENT1, 2, ...). Leaves the previous framebuffer
  // binding in place. kInvalidArgument for a side < 1 or above the limits (naming the size),
  // kUnavailable if the GL rejects the combination (incomplete framebuffer) or has too few
  // colour attachments.
  static Expected<Framebuffer> Create(const GlContext& context, int width, int height,
                                      const std::vector<AttachmentFormat>& extra = {});

  Framebuffer(Framebuffer&& other) noexcept;
  Framebuffer& operator=(Framebuffer&& other) noexcept;
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  ~Framebuffer();

  [[nodiscard]] int Width() const { return width_; }
  [[nodiscard]] int Height() const { return height_; }
  [[nodiscard]] int ExtraCount() const { return static_cast<int>(extra_.size()); }
  [[nodiscard]] AttachmentFormat ExtraFormat(int index) const { return extra_[index]; }
  // GL names, for code that draws with GL directly.
  [[nodiscard]] unsigned int Handle() const { return framebuffer_; }
  [[nodiscard]] unsigned int ColourTexture() const { return textures_.front(); }

  // Binds the framebuffer for drawing and reading, enables drawing into every attachment and
  // sets the viewport to the whole target.
  void Bind() const;
  // Binds it and clears colour attachment 0 to (red, green, blue, alpha) (each in [0, 1]), every
  // extra attachment to zero and depth to 1.
  void Clear(float red, float green, float blue, float alpha) const;

  // Colour attachment 0 as 8-bit BGR (CV_8UC3) or BGRA (CV_8UC4, `with_alpha`), top-left origin.
  // Waits for rendering to finish. kInternal if the GL reports an error.
  // Buffers: GL's bottom-up rows land in a scratch image kept from call to call, and the result is
  // written into an image the framebuffer also keeps and hands out again on the next call as long
  // as the caller has let go of the previous one (cv::Mat reference count); an image the caller
  // still holds is never written to again (a new one is allocated instead). So reading back every
  // frame allocates nothing once the caller drops each frame before reading the next.
  [[nodiscard]] Expected<cv::Mat> ReadColour(bool with_alpha = false) const;
  // The same into `out`, which is reallocated only when it does not already have this size and
  // type (a caller reading every frame into one cv::Mat allocates nothing).
  [[nodiscard]] Expected<void> ReadColourInto(cv::Mat& out, bool with_alpha = false) const;
  // Extra attachment `index` (0-based, < ExtraCount()) in the cv::Mat type listed at
  // AttachmentFormat, top-left origin; the read-back scratch is reused as for ReadColour. The
  // result is a new image.
  [[nodiscard]] Expected<cv::Mat> ReadAttachment(int index) const;

 private:
  Framebuffer(const GlContext& context, int width, int height, std::vector<AttachmentFormat> extra);
  void Release();

  const GlContext* context_;
  int width_;
  int height_;
  std::vector<AttachmentFormat> extra_;
  unsigned int framebuffer_ = 0;
  unsigned int depth_stencil_ = 0;
  std::vector<unsigned int> textures_;  // colour attachment 0, then the extras
  // Read-back buffers (see ReadColour): GL's bottom-up rows, and the last colour image handed out.
  mutable cv::Mat readback_;
  mutable cv::Mat converted_;  // BGR, still bottom-up
  mutable cv::Mat colour_;
};

}  // namespace swan::render
