// swan_studio_preview: renders studio clips to PNGs for looking at them, makes the contact sheets
// committed under tests/data/studio/, and times rendering.
//
//   swan_studio_preview --clip dancer --size 640x360 --frames 0,20,40,60,80 --out /tmp/dancer
//       writes frame_NNN.png, mask_NNN.png and sheet.png (the frames in a row, masks below)
//   swan_studio_preview --clip whale-breach --time
//       renders the whole clip at the clip's size (default 1280x720) and prints ms per frame
//   swan_studio_preview --model /usr/share/assimp/models/FBX/huesitos.fbx --out /tmp/huesitos
//       the same for an animated model file (the studio's model subject)
//
// A developer tool, not a test: it prints.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/studio/studio_scene.h"
#include "render/gl/gl_context.h"
#include "render/studio/studio_renderer.h"

namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "swan_studio_preview: %s\n", message.c_str());
  return 1;
}

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) out.push_back(std::stoi(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string clip = "dancer";
  std::string size;
  std::string frames_text = "0,20,40,60,80";
  std::filesystem::path out = ".";
  std::string background;
  std::string camera;
  std::string colors;
  std::string model;
  bool time = false;
  int sheet_width = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (arg == "--clip") {
      clip = next();
    } else if (arg == "--size") {
      size = next();
    } else if (arg == "--frames") {
      frames_text = next();
    } else if (arg == "--out") {
      out = next();
    } else if (arg == "--background") {
      background = next();
    } else if (arg == "--camera") {
      camera = next();
    } else if (arg == "--colors") {
      colors = next();
    } else if (arg == "--model") {
      model = next();
    } else if (arg == "--sheet-width") {
      sheet_width = std::stoi(next());
    } else if (arg == "--time") {
      time = true;
    } else {
      return Fail("unknown argument " + arg);
    }
  }
  // --model FILE films an animated model file instead of a named clip.
  auto params = model.empty()
                    ? swan::studio::StudioClipParams(clip)
                    : swan::Expected<swan::studio::StudioParams>(swan::studio::StudioParams{});
  if (!params) return Fail(params.error().message);
  if (!model.empty()) {
    params->subject = swan::studio::StudioSubject::kModel;
    params->model_file = model;
    clip = std::filesystem::path(model).filename().string();
  }
  if (!size.empty()) {
    const auto x = size.find('x');
    params->width_px = std::stoi(size.substr(0, x));
    params->height_px = std::stoi(size.substr(x + 1));
  }
  if (!colors.empty()) params->colors = colors;
  auto json = swan::studio::StudioParamTable().ToJson(*params);
  if (!background.empty()) json["background"] = background;
  if (!camera.empty()) json["camera"] = camera;
  auto checked = swan::studio::StudioParamTable().FromJson(json);
  if (!checked) return Fail(checked.error().message);
  *params = *checked;

  const auto build_start = std::chrono::steady_clock::now();
  auto scene = swan::studio::BuildStudioScene(*params);
  if (!scene) return Fail(scene.error().message);
  const double build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - build_start)
          .count();
  auto context = swan::render::GlContext::CreateOffscreen();
  if (!context) return Fail(context.error().message);

  if (time) {
    auto renderer = swan::render::StudioRenderer::Create(**context, *scene);
    if (!renderer) return Fail(renderer.error().message);
    double pose_ms = 0.0;
    double render_ms = 0.0;
    for (int i = 0; i < scene->FrameCount(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto posed = scene->Frame(i);
      const auto t1 = std::chrono::steady_clock::now();
      auto images = (*renderer)->Render(posed, params->surface_maps);
      const auto t2 = std::chrono::steady_clock::now();
      if (!images) return Fail(images.error().message);
      pose_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
      render_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    }
    const auto clip_start = std::chrono::steady_clock::now();
    auto rendered = swan::render::RenderStudioClip(**context, *scene);
    if (!rendered) return Fail(rendered.error().message);
    const double clip_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - clip_start)
            .count();
    const int n = scene->FrameCount();
    std::printf(
        "{\"clip\": \"%s\", \"size\": \"%dx%d\", \"frames\": %d, \"supersample\": %d, "
        "\"build_ms\": %.1f, \"pose_ms_per_frame\": %.2f, \"render_ms_per_frame\": %.2f, "
        "\"clip_ms_per_frame\": %.2f, \"renderer\": \"%s\"}\n",
        clip.c_str(), params->width_px, params->height_px, n, params->supersample, build_ms,
        pose_ms / n, render_ms / n, clip_ms / n, (*context)->RendererString().c_str());
    return 0;
  }

  auto renderer = swan::render::StudioRenderer::Create(**context, *scene);
  if (!renderer) return Fail(renderer.error().message);
  std::filesystem::create_directories(out);
  std::vector<cv::Mat> tiles;
  std::vector<cv::Mat> masks;
  for (const int i : ParseList(frames_text)) {
    if (i < 0 || i >= scene->FrameCount()) return Fail("frame out of range");
    auto images = (*renderer)->Render(scene->Frame(i), true);
    if (!images) return Fail(images.error().message);
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%03d.png", i);
    cv::imwrite((out / name).string(), images->bgr);
    std::snprintf(name, sizeof(name), "mask_%03d.png", i);
    cv::imwrite((out / name).string(), images->mask);
    tiles.push_back(images->bgr);
    cv::Mat mask_bgr;
    cv::cvtColor(images->mask, mask_bgr, cv::COLOR_GRAY2BGR);
    masks.push_back(mask_bgr);
  }
  cv::Mat top;
  cv::Mat bottom;
  cv::hconcat(tiles, top);
  cv::hconcat(masks, bottom);
  cv::Mat sheet;
  cv::vconcat(top, bottom, sheet);
  if (sheet_width > 0 && sheet.cols > sheet_width) {
    cv::resize(sheet, sheet, cv::Size(sheet_width, sheet.rows * sheet_width / sheet.cols), 0, 0,
               cv::INTER_AREA);
  }
  cv::imwrite((out / "sheet.png").string(), sheet);
  std::printf("wrote %s (build %.0f ms)\n", (out / "sheet.png").string().c_str(), build_ms);
  return 0;
}
