// Times reading back a framebuffer's colour at WIDTH x HEIGHT (default 2560 x 1440): the former
// Framebuffer::ReadColour (a new bottom-up image and a new result image on every call,
// re-implemented here verbatim as the baseline) against the current one (buffers kept and reused)
// and ReadColourInto with one caller-owned image. Prints median milliseconds per read.
//   readback_timing [WIDTH HEIGHT [READS]]
#include <glad/gl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "render/gl/framebuffer.h"
#include "render/gl/gl_context.h"

namespace {

using Clock = std::chrono::steady_clock;

// The read-back of Framebuffer::ReadColour before buffers were reused.
cv::Mat FormerReadColour(const GladGLContext& gl, const swan::render::Framebuffer& fb) {
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fb.Handle());
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
  cv::Mat bottom_up(fb.Height(), fb.Width(), CV_8UC4);
  gl.ReadPixels(0, 0, fb.Width(), fb.Height(), GL_BGRA, GL_UNSIGNED_BYTE, bottom_up.data);
  cv::Mat out(fb.Height(), fb.Width(), CV_8UC3);
  for (int y = 0; y < fb.Height(); ++y) {
    cv::Mat target_row = out.row(y);
    cv::cvtColor(bottom_up.row(fb.Height() - 1 - y), target_row, cv::COLOR_BGRA2BGR);
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  return out;
}

double MedianMs(int reads, const std::function<void()>& read) {
  std::vector<double> ms;
  for (int i = 0; i < reads; ++i) {
    const auto start = Clock::now();
    read();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int width = argc > 2 ? std::atoi(argv[1]) : 2560;
  const int height = argc > 2 ? std::atoi(argv[2]) : 1440;
  const int reads = argc > 3 ? std::max(1, std::atoi(argv[3])) : 20;
  auto context = swan::render::GlContext::CreateOffscreen();
  if (!context) {
    std::fprintf(stderr, "no GL context: %s\n", context.error().message.c_str());
    return 77;
  }
  const GladGLContext& gl = (*context)->Gl();
  auto fb = swan::render::Framebuffer::Create(**context, width, height);
  if (!fb) {
    std::fprintf(stderr, "%s\n", fb.error().message.c_str());
    return 1;
  }
  fb->Clear(0.2F, 0.4F, 0.6F, 1.0F);
  gl.Finish();
  // What a renderer's caller does: take the frame, use it, drop it before the next.
  const double former = MedianMs(reads, [&] { cv::Mat frame = FormerReadColour(gl, *fb); });
  const double current = MedianMs(reads, [&] {
    auto frame = fb->ReadColour();
    if (!frame) std::exit(1);
  });
  cv::Mat kept;
  const double into = MedianMs(reads, [&] {
    if (!fb->ReadColourInto(kept)) std::exit(1);
  });
  cv::Mat rgba(height, width, CV_8UC4);
  const double raw_rgba = MedianMs(reads, [&] {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fb->Handle());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  });
  const double raw_bgra = MedianMs(reads, [&] {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fb->Handle());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, 0, width, height, GL_BGRA, GL_UNSIGNED_BYTE, rgba.data);
  });
  std::printf("colour read-back %dx%d on %s (%s), median of %d reads:\n", width, height,
              std::string((*context)->ProviderName()).c_str(), (*context)->RendererString().c_str(),
              reads);
  std::printf("  former ReadColour (allocating):  %8.2f ms\n", former);
  std::printf("  ReadColour (reused buffers):     %8.2f ms\n", current);
  std::printf("  ReadColourInto (caller's Mat):   %8.2f ms\n", into);
  std::printf("  glReadPixels alone, GL_RGBA:     %8.2f ms\n", raw_rgba);
  std::printf("  glReadPixels alone, GL_BGRA:     %8.2f ms\n", raw_bgra);
  return 0;
}
