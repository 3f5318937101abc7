#include "app/cli/bench_command.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/cli/render_command.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/show/show_renderer.h"
#include "render/show/synthetic_show.h"

namespace swan::cli {
namespace {

// The measured frames sample the synthetic show's formation phase, [0.2, 0.8] of its duration.
constexpr double kFirstFraction = 0.25;
constexpr double kLastFraction = 0.75;

struct Stats {
  double median_ms = 0.0;
  double mean_ms = 0.0;
  double min_ms = 0.0;
  double max_ms = 0.0;
};

Stats Summarise(std::vector<double> ms) {
  Stats s;
  std::sort(ms.begin(), ms.end());
  const std::size_t n = ms.size();
  s.median_ms = n % 2 == 1 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  double sum = 0.0;
  for (double v : ms) sum += v;
  s.mean_ms = sum / static_cast<double>(n);
  s.min_ms = ms.front();
  s.max_ms = ms.back();
  return s;
}

nlohmann::json StatsJson(const Stats& s) {
  return {{"median", s.median_ms}, {"mean", s.mean_ms}, {"min", s.min_ms}, {"max", s.max_ms}};
}

}  // namespace

int BenchRenderCommand(const GlobalOptions& global, const BenchRenderOptions& options) {
  auto size = ParseImageSize(options.size);
  if (!size) return ReportError(global, size.error());
  auto preset = render::ParseCameraPreset(options.camera);
  if (!preset) return ReportError(global, preset.error());
  if (options.frames < 1 || options.frames > 100000 || options.warmup_frames < 0 ||
      options.warmup_frames > 1000) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "--frames must be in [1, 100000] and --warmup in [0, 1000]"});
  }
  render::SyntheticShowParams params;
  params.drone_count = options.drones;
  auto show = render::MakeSyntheticShow(params);
  if (!show) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument, show.error().message});
  }

  auto context = render::GlContext::CreateOffscreen();
  if (!context) return ReportError(global, context.error());
  auto renderer = render::ShowRenderer::Create(**context);
  if (!renderer) return ReportError(global, renderer.error());
  (*renderer)->SetShow(*show);
  const double aspect = static_cast<double>(size->width) / size->height;
  const render::Camera camera = render::PresetCamera(*preset, (*renderer)->ShowBox(), aspect);
  const render::ShowRenderOptions render_options;

  const auto time_of = [&](int i) {
    const double fraction =
        kFirstFraction + (kLastFraction - kFirstFraction) * i / std::max(1, options.frames - 1);
    return fraction * show->duration_s;
  };
  using Clock = std::chrono::steady_clock;
  const auto measure = [&](bool readback) -> Expected<std::vector<double>> {
    for (int i = 0; i < options.warmup_frames; ++i) {
      auto ok = (*renderer)->RenderWithoutReadback(time_of(i), camera, size->width, size->height,
                                                   render_options);
      if (!ok) return tl::unexpected(ok.error());
    }
    std::vector<double> ms;
    ms.reserve(static_cast<std::size_t>(options.frames));
    for (int i = 0; i < options.frames; ++i) {
      const auto start = Clock::now();
      if (readback) {
        auto image =
            (*renderer)->Render(time_of(i), camera, size->width, size->height, render_options);
        if (!image) return tl::unexpected(image.error());
      } else {
        auto ok = (*renderer)->RenderWithoutReadback(time_of(i), camera, size->width, size->height,
                                                     render_options);
        if (!ok) return tl::unexpected(ok.error());
      }
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    return ms;
  };
  auto draw = measure(false);
  if (!draw) return ReportError(global, draw.error());
  auto with_readback = measure(true);
  if (!with_readback) return ReportError(global, with_readback.error());
  const Stats draw_stats = Summarise(*draw);
  const Stats readback_stats = Summarise(*with_readback);
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  if (global.json) {
    std::cout << nlohmann::json{{"benchmark", "render"},
                                {"drones", options.drones},
                                {"width", size->width},
                                {"height", size->height},
                                {"camera", options.camera},
                                {"frames", options.frames},
                                {"draw_ms", StatsJson(draw_stats)},
                                {"draw_and_readback_ms", StatsJson(readback_stats)},
                                {"renderer", (*context)->RendererString()},
                                {"gl_provider", std::string((*context)->ProviderName())},
                                {"gl_version", (*context)->VersionString()},
                                {"cpu_threads", threads}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("render: %d drones, %dx%d, %s camera, %d frames on %s (%s, %d CPU threads)\n",
              options.drones, size->width, size->height, options.camera.c_str(), options.frames,
              (*context)->RendererString().c_str(), std::string((*context)->ProviderName()).c_str(),
              threads);
  std::printf("  draw:            %.2f ms per frame (median; mean %.2f, min %.2f, max %.2f)\n",
              draw_stats.median_ms, draw_stats.mean_ms, draw_stats.min_ms, draw_stats.max_ms);
  std::printf("  draw + readback: %.2f ms per frame (median; mean %.2f, min %.2f, max %.2f)\n",
              readback_stats.median_ms, readback_stats.mean_ms, readback_stats.min_ms,
              readback_stats.max_ms);
  return 0;
}

}  // namespace swan::cli
