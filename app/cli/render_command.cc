#include "app/cli/render_command.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <span>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/media/video_writer.h"
#include "core/model/any_show.h"
#include "core/model/show_plan.h"
#include "core/model/video.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/show/show_renderer.h"

namespace swan::cli {
namespace fs = std::filesystem;
namespace {

constexpr int kMaxSidePx = 16384;
constexpr double kMaxFps = 240.0;
// Progress lines for videos: one per this fraction of the frames.
constexpr double kProgressStep = 0.1;

struct RenderInput {
  Show show;
  std::string kind;                    // "show plan" or "safe show"
  fs::path show_dir;                   // the artifact the show came from
  std::optional<fs::path> source_dir;  // a video artifact, when one is known
  // The plan's time map (which video frame the formation depicts when); empty when unknown.
  std::vector<TimeMapKnot> time_map;
};

Expected<RenderInput> LoadShowArtifactDir(const fs::path& dir) {
  auto any = LoadAnyShow(dir);
  if (!any) return tl::unexpected(any.error());
  RenderInput input;
  input.show_dir = dir;
  input.show = std::move(any->show);
  input.kind = std::move(any->kind);
  if (input.kind == "show plan") {
    auto map = LoadTimeMap(dir);
    if (!map) return tl::unexpected(map.error());
    input.time_map = std::move(*map);
  }
  return input;
}

Expected<RenderInput> LoadInput(const pipeline::StageRegistry& registry, const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / kShowArtifactFile, ec)) return LoadShowArtifactDir(dir);
  if (!fs::exists(dir / pipeline::kProjectFileName, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "'" + dir.string() +
                         "' is neither a project folder (no project.json) nor a "
                         "show artifact (no show.json)");
  }
  auto project = pipeline::Project::Open(registry, dir);
  if (!project) return tl::unexpected(project.error());
  const std::vector<pipeline::StageReport> cached = pipeline::CachedStages(registry, *project);
  std::optional<fs::path> safety;
  std::optional<fs::path> plan;
  std::optional<fs::path> video;
  for (const auto& report : cached) {
    if (report.status == pipeline::StageStatus::kUnavailable) continue;
    if (report.stage == "safety") safety = report.dir;
    if (report.stage == "plan") plan = report.dir;
    if (report.stage == "video") video = report.dir;
  }
  const std::optional<fs::path> show_dir = safety ? safety : plan;
  if (!show_dir) {
    return MakeError(ErrorCode::kNotFound,
                     "no planned show in this project yet; run `swan run --to plan` (project '" +
                         dir.string() + "')");
  }
  auto input = LoadShowArtifactDir(*show_dir);
  if (!input) return input;
  input->source_dir = video;
  if (plan && input->time_map.empty()) {
    // The safe show follows the plan's timing: its time map is the plan's.
    auto map = LoadTimeMap(*plan);
    if (!map) return tl::unexpected(map.error());
    input->time_map = std::move(*map);
  }
  return input;
}

// The width of the source frame scaled to `height` pixels tall.
int ScaledSourceWidth(const Video& source, int height) {
  return std::max(1, static_cast<int>(std::lround(static_cast<double>(height) * source.Width() /
                                                  source.Height())));
}

// Side by side: the source frame scaled to the show's height on the left.
cv::Mat BesideSource(const cv::Mat& show_frame, const Video& source, const cv::Mat& source_frame) {
  const int width = ScaledSourceWidth(source, show_frame.rows);
  cv::Mat scaled;
  cv::resize(source_frame, scaled, cv::Size(width, show_frame.rows), 0, 0,
             width < source_frame.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat out;
  cv::hconcat(scaled, show_frame, out);
  return out;
}

// The source frame shown at show time t: the frame the formation depicts then (the plan's time
// map; the first frame during takeoff, the last during landing), or, for a plan saved without a
// map, the frame at video time t; held at the clip's ends.
cv::Mat SourceFrameAt(const Video& source, const std::vector<TimeMapKnot>& map, double t) {
  const int index = map.empty() ? static_cast<int>(std::floor(t * source.Fps() + 1e-9))
                                : static_cast<int>(std::lround(TimeMapFrameAt(map, t)));
  return source.Frame(std::clamp(index, 0, source.FrameCount() - 1));
}

Expected<void> WriteImage(const fs::path& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  const std::string extension = path.extension().string();
  if (!cv::imencode(extension, image, bytes)) {
    return MakeError(ErrorCode::kIo, "could not encode the image '" + path.string() + "'");
  }
  return WriteFileAtomic(path, std::as_bytes(std::span(bytes.data(), bytes.size())));
}

struct Validated {
  ImageSize size;
  render::CameraPreset camera = render::CameraPreset::kAudience;
  render::ShowRenderOptions render;
};

Expected<Validated> Validate(const RenderOptions& options) {
  Validated v;
  auto size = ParseImageSize(options.size);
  if (!size) return tl::unexpected(size.error());
  v.size = *size;
  auto camera = render::ParseCameraPreset(options.camera);
  if (!camera) return tl::unexpected(camera.error());
  v.camera = *camera;
  auto style = render::ParseDroneStyle(options.style);
  if (!style) return tl::unexpected(style.error());
  v.render.drone_style = *style;
  v.render.trail_s = options.trail_s;
  v.render.show_volume = !options.hide_volume;
  if (auto ok = v.render.Validate(); !ok) {
    return tl::unexpected(Error{ErrorCode::kInvalidArgument, ok.error().message});
  }
  if (options.image.empty() && options.video.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "nothing to render: give -o FRAME.png for an image or --video PREVIEW.mp4");
  }
  if (!options.image.empty() && !cv::haveImageWriter(options.image.string())) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot write an image named '" +
                                                      options.image.string() +
                                                      "'; use an extension such as .png or .jpg");
  }
  if (!std::isfinite(options.fps) || options.fps <= 0.0 || options.fps > kMaxFps) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--fps " + std::to_string(options.fps) + " must be in (0, 240]");
  }
  if (options.time_s && !std::isfinite(*options.time_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "--time must be a finite number of seconds");
  }
  if (!std::isfinite(options.orbit_deg)) {
    return MakeError(ErrorCode::kInvalidArgument, "--orbit-angle must be finite");
  }
  return v;
}

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Expected<ImageSize> ParseImageSize(const std::string& text) {
  const auto malformed = [&text] {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--size \"" + text + "\" is not WIDTHxHEIGHT in pixels, e.g. 1280x720");
  };
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return malformed();
  ImageSize size;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [width_end, width_error] = std::from_chars(begin, begin + x, size.width);
  const auto [height_end, height_error] = std::from_chars(begin + x + 1, end, size.height);
  if (x == 0 || width_error != std::errc() || width_end != begin + x ||
      height_error != std::errc() || height_end != end || x + 1 == text.size()) {
    return malformed();
  }
  if (size.width < 1 || size.height < 1) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--size " + text + " is a zero-size image; both sides must be at least 1");
  }
  if (size.width > kMaxSidePx || size.height > kMaxSidePx) {
    return MakeError(ErrorCode::kInvalidArgument, "--size " + text +
                                                      " is too large; each side "
                                                      "must be at most 16384 pixels");
  }
  return size;
}

int RenderCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                  const RenderOptions& options) {
  auto valid = Validate(options);
  if (!valid) return ReportError(global, valid.error());
  auto input = LoadInput(registry, options.input);
  if (!input) return ReportError(global, input.error());
  const Show& show = input->show;
  const double t = options.time_s.value_or(0.5 * show.duration_s);
  if (t < 0.0 || t > show.duration_s) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "--time " + std::to_string(t) + " is outside the show, [0, " +
                                         std::to_string(show.duration_s) + "] s"});
  }

  std::optional<Video> source;
  if (options.beside_source) {
    std::optional<fs::path> source_dir = input->source_dir;
    if (!options.source.empty()) source_dir = options.source;
    if (!source_dir) {
      return ReportError(global, Error{ErrorCode::kNotFound,
                                       "--beside-source needs a source video: this input has no "
                                       "cached `video` artifact; pass --source VIDEO_DIR"});
    }
    auto loaded = LoadVideo(*source_dir);
    if (!loaded) return ReportError(global, loaded.error().WithContext("source video"));
    if (loaded->FrameCount() == 0) {
      return ReportError(global,
                         Error{ErrorCode::kCorruptData,
                               "the source video '" + source_dir->string() + "' has no frames"});
    }
    source = std::move(*loaded);
  }

  auto context = render::GlContext::CreateOffscreen();
  if (!context) return ReportError(global, context.error());
  auto renderer = render::ShowRenderer::Create(**context);
  if (!renderer) return ReportError(global, renderer.error());
  (*renderer)->SetShow(show);
  const int width = valid->size.width;
  const int height = valid->size.height;
  const double aspect = static_cast<double>(width) / height;
  const auto camera_at = [&](double time_s) {
    double angle_deg = options.orbit_deg;
    // A video's orbit makes one full turn over the show.
    if (!options.video.empty() && show.duration_s > 0.0) {
      angle_deg += 360.0 * time_s / show.duration_s;
    }
    return render::PresetCamera(valid->camera, (*renderer)->ShowBox(), aspect, DegToRad(angle_deg));
  };
  const auto frame_at = [&](double time_s, double orbit_deg) -> Expected<cv::Mat> {
    const render::Camera camera =
        render::PresetCamera(valid->camera, (*renderer)->ShowBox(), aspect, DegToRad(orbit_deg));
    auto frame = (*renderer)->Render(time_s, camera, width, height, valid->render);
    if (!frame || !source) return frame;
    return BesideSource(*frame, *source, SourceFrameAt(*source, input->time_map, time_s));
  };

  nlohmann::json summary = {{"input", options.input.string()},
                            {"show", input->show_dir.string()},
                            {"kind", input->kind},
                            {"drones", show.DroneCount()},
                            {"renderer", (*context)->RendererString()},
                            {"gl_provider", std::string((*context)->ProviderName())}};

  if (!options.image.empty()) {
    auto frame = frame_at(t, options.orbit_deg);
    if (!frame) return ReportError(global, frame.error());
    if (auto written = WriteImage(options.image, *frame); !written) {
      return ReportError(global, written.error());
    }
    summary["image"] = {{"path", options.image.string()},
                        {"time_s", t},
                        {"width", frame->cols},
                        {"height", frame->rows}};
    if (!global.quiet && !global.json) {
      std::fprintf(stderr, "wrote %s (%dx%d, t = %.2f s, %s camera, %d drones)\n",
                   options.image.string().c_str(), frame->cols, frame->rows, t,
                   options.camera.c_str(), show.DroneCount());
    }
  }

  if (!options.video.empty()) {
    const int frames = static_cast<int>(std::floor(show.duration_s * options.fps + 1e-9)) + 1;
    const int video_width = source ? width + ScaledSourceWidth(*source, height) : width;
    media::VideoWriter writer;
    if (auto opened = writer.Open(options.video, video_width, height, options.fps); !opened) {
      return ReportError(global, opened.error());
    }
    const std::string note = writer.Note();
    if (!note.empty() && !global.quiet) std::fprintf(stderr, "note: %s\n", note.c_str());
    const auto started = std::chrono::steady_clock::now();
    double next_report = kProgressStep;
    for (int i = 0; i < frames; ++i) {
      const double time_s = std::min(i / options.fps, show.duration_s);
      const render::Camera camera = camera_at(time_s);
      auto frame = (*renderer)->Render(time_s, camera, width, height, valid->render);
      if (!frame) return ReportError(global, frame.error());
      const cv::Mat out =
          source ? BesideSource(*frame, *source, SourceFrameAt(*source, input->time_map, time_s))
                 : *frame;
      if (auto written = writer.Write(out); !written) return ReportError(global, written.error());
      const double done = static_cast<double>(i + 1) / frames;
      if (!global.quiet && done + 1e-9 >= next_report) {
        std::fprintf(stderr, "rendering %s: %3.0f%% (%d/%d frames)\n",
                     options.video.string().c_str(), 100.0 * done, i + 1, frames);
        while (next_report <= done + 1e-9) next_report += kProgressStep;
      }
    }
    const std::string encoder(writer.EncoderName());
    if (auto closed = writer.Close(); !closed) return ReportError(global, closed.error());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    summary["video"] = {{"path", options.video.string()},
                        {"frames", frames},
                        {"fps", options.fps},
                        {"width", video_width},
                        {"height", height},
                        {"beside_source", source.has_value()},
                        {"encoder", encoder},
                        {"note", note},
                        {"seconds", seconds}};
    if (!global.quiet && !global.json) {
      std::fprintf(stderr, "wrote %s (%d frames, %dx%d at %.3g fps, %.1f s)\n",
                   options.video.string().c_str(), frames, video_width, height, options.fps,
                   seconds);
    }
  }
  if (global.json) std::cout << summary.dump(2) << "\n";
  return 0;
}

}  // namespace swan::cli
