#include "ui/project_artifacts.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/common/atomic_file.h"
#include "core/model/any_show.h"
#include "core/model/artifact_io.h"
#include "core/pipeline/artifact_store.h"

namespace swan::ui {
namespace fs = std::filesystem;
namespace {

Expected<SourceClip> ReadClip(const fs::path& dir) {
  const fs::path file = dir / "video.json";
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  const auto json = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  SourceClip clip;
  clip.dir = dir;
  if (!json.is_object() || !json.contains("width") || !json.contains("height") ||
      !json.contains("fps") || !json.contains("frame_count") || !json["width"].is_number() ||
      !json["height"].is_number() || !json["fps"].is_number() || !json["frame_count"].is_number()) {
    return MakeError(ErrorCode::kCorruptData,
                     "'" + file.string() + "' lacks width, height, fps or frame_count");
  }
  clip.width = json["width"].get<int>();
  clip.height = json["height"].get<int>();
  clip.fps = json["fps"].get<double>();
  clip.frame_count = json["frame_count"].get<int>();
  if (clip.width < 1 || clip.height < 1 || !(clip.fps > 0.0) || clip.frame_count < 1) {
    return MakeError(ErrorCode::kCorruptData,
                     "'" + file.string() + "' describes an empty or invalid clip");
  }
  return clip;
}

}  // namespace

fs::path SourceClip::FramePath(int index) const {
  const int clamped = std::clamp(index, 0, std::max(0, frame_count - 1));
  return dir / "frames" / internal::FrameFileName(clamped);
}

fs::path ProjectArtifacts::DirOf(std::string_view stage) const {
  for (const auto& [name, dir] : dirs) {
    if (name == stage) return dir;
  }
  return {};
}

Expected<ProjectArtifacts> LoadProjectArtifacts(const std::vector<pipeline::StageReport>& reports) {
  ProjectArtifacts out;
  for (const pipeline::StageReport& report : reports) {
    if (report.status == pipeline::StageStatus::kUnavailable || report.dir.empty()) continue;
    out.dirs.emplace_back(report.stage, report.dir);
    for (const Diagnostic& d : report.diagnostics) out.diagnostics.push_back({report.stage, d});
    if (report.stage == "plan" || report.stage == "safety") {
      auto loaded = LoadAnyShow(report.dir);
      if (!loaded) return tl::unexpected(loaded.error());
      auto show = std::make_shared<const Show>(std::move(loaded->show));
      if (report.stage == "plan") {
        out.plan = std::move(show);
        auto map = LoadTimeMap(report.dir);
        if (!map) return tl::unexpected(map.error());
        out.time_map = std::move(*map);
      } else {
        out.safe = std::move(show);
        auto certificate = LoadSafetyCertificate(report.dir);
        if (!certificate) return tl::unexpected(certificate.error());
        out.certificate = std::move(*certificate);
      }
    } else if (report.stage == "video") {
      auto clip = ReadClip(report.dir);
      if (!clip) return tl::unexpected(clip.error());
      out.clip = std::move(*clip);
    } else if (report.stage == "segment") {
      out.masks_dir = report.dir;
    } else if (report.stage == "track") {
      auto tracks = LoadTrackSet(report.dir);
      if (!tracks) return tl::unexpected(tracks.error());
      out.tracks = std::make_shared<const TrackSet>(std::move(*tracks));
    } else if (report.stage == "export") {
      out.export_dir = report.dir;
    }
  }
  return out;
}

Expected<int> CopyExportFiles(const fs::path& export_dir, const fs::path& target) {
  std::error_code ec;
  if (!fs::is_directory(export_dir, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "the export artifact '" + export_dir.string() + "' is missing");
  }
  fs::create_directories(target, ec);
  if (ec) {
    return MakeError(ErrorCode::kIo,
                     "cannot create the folder '" + target.string() + "': " + ec.message());
  }
  int copied = 0;
  for (auto it = fs::recursive_directory_iterator(export_dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path relative = fs::relative(it->path(), export_dir, ec);
    if (ec) break;
    if (it->is_directory(ec)) {
      fs::create_directories(target / relative, ec);
      if (ec) {
        return MakeError(ErrorCode::kIo, "cannot create the folder '" +
                                             (target / relative).string() + "': " + ec.message());
      }
      continue;
    }
    if (relative == fs::path(pipeline::kManifestFileName)) continue;
    fs::copy_file(it->path(), target / relative, fs::copy_options::overwrite_existing, ec);
    if (ec) {
      return MakeError(ErrorCode::kIo,
                       "cannot write '" + (target / relative).string() + "': " + ec.message());
    }
    ++copied;
  }
  if (ec) {
    return MakeError(ErrorCode::kIo, "cannot read the export artifact '" + export_dir.string() +
                                         "': " + ec.message());
  }
  return copied;
}

}  // namespace swan::ui
