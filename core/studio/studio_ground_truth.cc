#include "core/studio/studio_ground_truth.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/model/artifact_io.h"

namespace swan::studio {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-studio-truth";
constexpr int kVersion = 1;
constexpr char kMetaFile[] = "ground_truth.json";
constexpr char kSurfaceDir[] = "surface";
constexpr int kMaxExtentPx = 1 << 14;
constexpr int kMaxFrames = 1 << 20;

nlohmann::json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::optional<Eigen::Vector3d> VectorFrom(const nlohmann::json& value) {
  if (!value.is_array() || value.size() != 3) return std::nullopt;
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) {
    if (!value[static_cast<std::size_t>(k)].is_number()) return std::nullopt;
    out[k] = value[static_cast<std::size_t>(k)].get<double>();
    if (!std::isfinite(out[k])) return std::nullopt;
  }
  return out;
}

// Swaps channels 0 and 2: in memory (part, u, v), in the file's BGR order (v, u, part), so that
// RGB readers see R = part.
cv::Mat SwapOuterChannels(const cv::Mat& image) {
  cv::Mat out;
  cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace

SurfaceSample DecodeSurfacePixel(const cv::Vec3w& pixel) {
  SurfaceSample sample;
  sample.part = pixel[0];
  sample.u = static_cast<float>(pixel[1]) / static_cast<float>(kSurfaceCoordinateScale);
  sample.v = static_cast<float>(pixel[2]) / static_cast<float>(kSurfaceCoordinateScale);
  return sample;
}

cv::Vec3w EncodeSurfacePixel(const SurfaceSample& sample) {
  if (sample.part <= 0) return cv::Vec3w(0, 0, 0);
  auto quantise = [](float value) {
    const float clamped = std::clamp(value, 0.0F, 1.0F);
    return static_cast<unsigned short>(std::lround(clamped * kSurfaceCoordinateScale));
  };
  return cv::Vec3w(static_cast<unsigned short>(std::min(sample.part, 65535)), quantise(sample.u),
                   quantise(sample.v));
}

Expected<void> SaveStudioGroundTruth(const StudioGroundTruth& truth, const fs::path& dir,
                                     const Progress& progress) {
  const int frames = truth.FrameCount();
  if (truth.masks.Width() != truth.width || truth.masks.Height() != truth.height ||
      static_cast<int>(truth.cameras.size()) != frames ||
      (!truth.surface.empty() && static_cast<int>(truth.surface.size()) != frames)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "studio ground truth: masks, surface maps and cameras disagree in size or "
                     "frame count");
  }
  for (const auto& map : truth.surface) {
    if (map.type() != CV_16UC3 || map.cols != truth.width || map.rows != truth.height) {
      return MakeError(ErrorCode::kInvalidArgument, "studio ground truth: a surface map is not a " +
                                                        std::to_string(truth.width) + "x" +
                                                        std::to_string(truth.height) +
                                                        " CV_16UC3 image");
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return MakeError(ErrorCode::kIo, "cannot create " + dir.string() + ": " + ec.message());
  if (auto ok = SaveMaskSequence(truth.masks, dir, progress.Sub(0.0, 0.3)); !ok) return ok;
  if (!truth.surface.empty()) {
    std::vector<cv::Mat> files(truth.surface.size());
    tbb::parallel_for(std::size_t{0}, files.size(),
                      [&](std::size_t i) { files[i] = SwapOuterChannels(truth.surface[i]); });
    if (auto ok =
            swan::internal::SavePngSequence(files, dir / kSurfaceDir, progress.Sub(0.3, 0.98));
        !ok) {
      return ok;
    }
  }
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& part : truth.parts) parts.push_back({{"id", part.id}, {"name", part.name}});
  nlohmann::json cameras = nlohmann::json::array();
  for (const auto& camera : truth.cameras) {
    cameras.push_back({{"eye", VectorJson(camera.eye)},
                       {"target", VectorJson(camera.target)},
                       {"up", VectorJson(camera.up)},
                       {"vertical_fov_deg", camera.vertical_fov_deg},
                       {"near_m", camera.near_m},
                       {"far_m", camera.far_m}});
  }
  const nlohmann::json meta = {
      {"format", kFormat},
      {"version", kVersion},
      {"width", truth.width},
      {"height", truth.height},
      {"frame_count", frames},
      {"fps", truth.fps},
      {"surface_maps", !truth.surface.empty()},
      {"surface_encoding", "16-bit RGB PNG: R = part id, G = u * 65535, B = v * 65535"},
      {"parts", parts},
      {"cameras", cameras}};
  if (auto ok = swan::internal::WriteJsonFile(dir / kMetaFile, meta); !ok) return ok;
  progress.Report(1.0, "ground truth saved");
  return {};
}

Expected<StudioGroundTruth> LoadStudioGroundTruth(const fs::path& dir, const Progress& progress) {
  if (auto ok = swan::internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path meta_file = dir / kMetaFile;
  auto meta = swan::internal::ReadJsonFile(meta_file);
  if (!meta) return tl::unexpected(meta.error());
  swan::internal::JsonReader reader(*meta, meta_file);
  reader.ExpectFormat(kFormat, kVersion);
  StudioGroundTruth truth;
  truth.width = reader.Int("width", 1, kMaxExtentPx);
  truth.height = reader.Int("height", 1, kMaxExtentPx);
  const int frames = reader.Int("frame_count", 0, kMaxFrames);
  truth.fps = reader.Double("fps", 1e-6, 1e6);
  const bool surface_maps = reader.Bool("surface_maps");
  const nlohmann::json* parts = reader.Member("parts");
  const nlohmann::json* cameras = reader.Member("cameras");
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  if (!parts->is_array() || !cameras->is_array() || static_cast<int>(cameras->size()) != frames) {
    return tl::unexpected(swan::internal::CorruptFile(
        meta_file, "'parts' must be an array and 'cameras' an array of frame_count entries"));
  }
  for (const auto& part : *parts) {
    if (!part.is_object() || !part.contains("id") || !part["id"].is_number_integer() ||
        !part.contains("name") || !part["name"].is_string()) {
      return tl::unexpected(
          swan::internal::CorruptFile(meta_file, "a part lacks an integer id or a name"));
    }
    truth.parts.push_back(StudioPart{part["id"].get<int>(), part["name"].get<std::string>()});
  }
  for (const auto& entry : *cameras) {
    StudioCamera camera;
    const auto eye =
        entry.is_object() && entry.contains("eye") ? VectorFrom(entry["eye"]) : std::nullopt;
    const auto target =
        entry.is_object() && entry.contains("target") ? VectorFrom(entry["target"]) : std::nullopt;
    const auto up =
        entry.is_object() && entry.contains("up") ? VectorFrom(entry["up"]) : std::nullopt;
    if (!eye || !target || !up || !entry.contains("vertical_fov_deg") ||
        !entry["vertical_fov_deg"].is_number() || !entry.contains("near_m") ||
        !entry["near_m"].is_number() || !entry.contains("far_m") || !entry["far_m"].is_number()) {
      return tl::unexpected(swan::internal::CorruptFile(meta_file, "a camera entry is malformed"));
    }
    camera.eye = *eye;
    camera.target = *target;
    camera.up = *up;
    camera.vertical_fov_deg = entry["vertical_fov_deg"].get<double>();
    camera.near_m = entry["near_m"].get<double>();
    camera.far_m = entry["far_m"].get<double>();
    truth.cameras.push_back(camera);
  }
  auto masks = LoadMaskSequence(dir, progress.Sub(0.0, 0.3));
  if (!masks) return tl::unexpected(masks.error());
  if (masks->FrameCount() != frames || masks->Width() != truth.width ||
      masks->Height() != truth.height) {
    return tl::unexpected(swan::internal::CorruptFile(
        dir / "masks.json",
        "the masks' size or count disagrees with " + meta_file.filename().string()));
  }
  truth.masks = std::move(*masks);
  if (surface_maps) {
    truth.surface.resize(static_cast<std::size_t>(frames));
    std::mutex mutex;
    std::optional<Error> failure;
    std::atomic<int> done{0};
    const Progress maps = progress.Sub(0.3, 1.0);
    tbb::parallel_for(0, frames, [&](int i) {
      if (maps.IsCancelled()) return;
      const fs::path file = dir / kSurfaceDir / swan::internal::FrameFileName(i);
      std::error_code ec;
      std::optional<Error> error;
      cv::Mat image;
      if (!fs::is_regular_file(file, ec)) {
        error = Error{ErrorCode::kNotFound, "surface map " + file.string() + " is missing"};
      } else {
        image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
        if (image.empty()) {
          error = swan::internal::CorruptFile(file, "is not a readable PNG");
        } else if (image.type() != CV_16UC3 || image.cols != truth.width ||
                   image.rows != truth.height) {
          error = swan::internal::CorruptFile(file, "is not a " + std::to_string(truth.width) +
                                                        "x" + std::to_string(truth.height) +
                                                        " 16-bit 3-channel image");
        }
      }
      if (error) {
        const std::lock_guard lock(mutex);
        if (!failure) failure = error;
        return;
      }
      truth.surface[static_cast<std::size_t>(i)] = SwapOuterChannels(image);
      maps.Report(static_cast<double>(++done) / std::max(frames, 1), "reading surface maps");
    });
    if (failure) return tl::unexpected(*failure);
    if (maps.IsCancelled())
      return MakeError(ErrorCode::kCancelled, "loading ground truth cancelled");
  }
  progress.Report(1.0, "ground truth loaded");
  return truth;
}

Expected<void> SaveStudioClip(const StudioClip& clip, const fs::path& dir,
                              const Progress& progress) {
  if (auto ok = SaveVideo(clip.video, dir / "video", progress.Sub(0.0, 0.5)); !ok) return ok;
  return SaveStudioGroundTruth(clip.truth, dir / "ground_truth", progress.Sub(0.5, 1.0));
}

Expected<StudioClip> LoadStudioClip(const fs::path& dir, const Progress& progress) {
  StudioClip clip;
  auto video = LoadVideo(dir / "video", progress.Sub(0.0, 0.5));
  if (!video) return tl::unexpected(video.error());
  auto truth = LoadStudioGroundTruth(dir / "ground_truth", progress.Sub(0.5, 1.0));
  if (!truth) return tl::unexpected(truth.error());
  if (truth->FrameCount() != video->FrameCount() || truth->width != video->Width() ||
      truth->height != video->Height()) {
    return tl::unexpected(swan::internal::CorruptFile(
        dir / "ground_truth", "the ground truth does not match the video's size or length"));
  }
  clip.video = std::move(*video);
  clip.truth = std::move(*truth);
  return clip;
}

}  // namespace swan::studio
