#include "core/report/report_stage.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/model/flight_log.h"
#include "core/model/safe_show.h"
#include "core/model/safety_certificate.h"
#include "core/prompt/prompt_spec.h"
#include "core/report/report.h"

namespace swan::report {
namespace fs = std::filesystem;

namespace {

// Stills are scaled down to this width before they are embedded.
constexpr int kStillWidthPx = 480;

std::optional<nlohmann::json> ReadJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

// The first frame of the video artifact, scaled down and re-encoded as PNG.
std::optional<std::string> FirstFrame(const fs::path& video_dir) {
  const fs::path file = video_dir / "frames" / "000000.png";
  if (!fs::exists(file)) return std::nullopt;
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (image.empty()) return std::nullopt;
  if (image.cols > kStillWidthPx) {
    cv::Mat small;
    const double scale = static_cast<double>(kStillWidthPx) / image.cols;
    cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
    image = small;
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) return std::nullopt;
  return std::string(png.begin(), png.end());
}

}  // namespace

ReportInputs GatherReportInputs(const pipeline::StageContext& ctx) {
  ReportInputs in;
  auto note = [&in](const std::string& what, const Error& error) {
    in.notes.push_back(what + " is not available: " + error.message);
  };
  if (auto prompt = LoadPromptSpec(ctx.Input("prompt").dir)) {
    in.prompt = ToJson(*prompt);
    if (!prompt->original_prompt.empty()) in.title = "SWAN show: " + prompt->original_prompt;
  } else {
    note("The structured prompt", prompt.error());
  }
  if (auto still = FirstFrame(ctx.Input("video").dir)) {
    in.stills.push_back({"reference video, first frame", *still});
  }
  if (auto metrics = ReadJson(ctx.Input("track").dir / "track_metrics.json")) {
    in.track_metrics = *metrics;
  }
  if (auto safe = LoadSafeShow(ctx.Input("safety").dir)) {
    in.safe_show = std::move(*safe);
  } else {
    note("The safe show", safe.error());
  }
  if (auto certificate = LoadSafetyCertificate(ctx.Input("safety").dir)) {
    in.certificate = *certificate;
  } else if (certificate.error().code != ErrorCode::kNotFound) {
    note("The safety certificate", certificate.error());
  }
  if (auto log = LoadFlightLog(ctx.Input("simulate").dir)) {
    in.flight_log = std::move(*log);
  } else {
    note("The simulated flight", log.error());
  }
  for (const pipeline::StageInput& input : ctx.inputs) {
    const auto manifest = ReadJson(input.dir / "manifest.json");
    if (!manifest || !manifest->contains("compute_seconds") ||
        !(*manifest)["compute_seconds"].is_number()) {
      continue;
    }
    StageTiming timing;
    timing.stage = input.stage;
    timing.seconds = (*manifest)["compute_seconds"].get<double>();
    if (manifest->contains("backend") && (*manifest)["backend"].is_string()) {
      timing.backend = (*manifest)["backend"].get<std::string>();
    }
    in.timings.push_back(timing);
  }
  return in;
}

pipeline::StageDefinition ReportStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "report";
  stage.title = "Report";
  stage.doc = "Writes report.html and metrics.json";
  stage.inputs = {"prompt", "video", "segment", "track", "plan", "safety", "simulate"};
  stage.params = ReportParamTable().Schema();

  pipeline::StageBackend html;
  html.name = "html";
  html.doc = "Self-contained report.html (inline SVG charts, embedded stills) and metrics.json";
  html.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = ReportParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    const ReportInputs inputs = GatherReportInputs(ctx);
    auto report = BuildReport(inputs, *params, ctx.progress.Sub(0.05, 0.95));
    if (!report) return tl::unexpected<Error>(report.error());
    if (auto ok = WriteFileAtomic(ctx.output_dir / "metrics.json", report->metrics.dump(2) + "\n");
        !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    if (auto ok = WriteFileAtomic(ctx.output_dir / "report.html", report->html); !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    pipeline::StageOutcome outcome;
    outcome.diagnostics = std::move(report->diagnostics);
    return outcome;
  };
  stage.backends = {std::move(html)};
  stage.default_backend = "html";
  stage.describe = [](const fs::path& dir) -> Expected<nlohmann::json> {
    auto metrics = ReadJson(dir / "metrics.json");
    if (!metrics) {
      return MakeError(ErrorCode::kCorruptData,
                       "'" + (dir / "metrics.json").string() + "' is missing or not JSON");
    }
    return nlohmann::json{{"report", (dir / "report.html").string()},
                          {"figure4d", (*metrics)["figure4d"]},
                          {"notes", (*metrics)["notes"]}};
  };
  return stage;
}

}  // namespace swan::report
