#include "core/model/show_plan.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/model/artifact_io.h"
#include "core/model/show_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-show-plan";
// Loading the show's arrays is nearly all of the work.
constexpr double kShowShare = 0.95;

}  // namespace

Expected<void> ShowPlan::Validate() const {
  if (auto ok = show.Validate(); !ok) return ok;
  if (!std::isfinite(metres_per_pixel) || metres_per_pixel <= 0.0) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "metres per pixel " + std::to_string(metres_per_pixel) + " is not a positive number");
  }
  if (!image_to_world.allFinite()) {
    return MakeError(ErrorCode::kInvalidArgument, "the image-to-world matrix is not finite");
  }
  if (required_extra_drones < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "the required extra drone count is negative");
  }
  for (std::size_t i = 0; i < time_map.size(); ++i) {
    const TimeMapKnot& k = time_map[i];
    if (!std::isfinite(k.show_s) || !std::isfinite(k.video_frame) ||
        (i > 0 &&
         !(k.show_s > time_map[i - 1].show_s && k.video_frame >= time_map[i - 1].video_frame))) {
      return MakeError(
          ErrorCode::kInvalidArgument,
          "time map knot " + std::to_string(i) + " is not finite or not after the one before");
    }
  }
  return {};
}

double TimeMapFrameAt(const std::vector<TimeMapKnot>& map, double show_s) {
  if (map.empty()) return -1.0;
  if (show_s <= map.front().show_s) return map.front().video_frame;
  if (show_s >= map.back().show_s) return map.back().video_frame;
  const auto it = std::upper_bound(map.begin(), map.end(), show_s,
                                   [](double t, const TimeMapKnot& k) { return t < k.show_s; });
  const TimeMapKnot& b = *it;
  const TimeMapKnot& a = *(it - 1);
  return a.video_frame +
         (b.video_frame - a.video_frame) * (show_s - a.show_s) / (b.show_s - a.show_s);
}

double TimeMapShowTimeOf(const std::vector<TimeMapKnot>& map, double video_frame) {
  if (map.empty()) return -1.0;
  if (video_frame <= map.front().video_frame) return map.front().show_s;
  if (video_frame >= map.back().video_frame) return map.back().show_s;
  const auto it =
      std::upper_bound(map.begin(), map.end(), video_frame,
                       [](double f, const TimeMapKnot& k) { return f < k.video_frame; });
  const TimeMapKnot& b = *it;
  const TimeMapKnot& a = *(it - 1);
  const double span = b.video_frame - a.video_frame;
  return span > 0.0 ? a.show_s + (b.show_s - a.show_s) * (video_frame - a.video_frame) / span
                    : a.show_s;
}

double ShowPlan::VideoFrameAt(double show_s) const { return TimeMapFrameAt(time_map, show_s); }

namespace {

// Reads show.json's optional time_map into `out`.
void ReadTimeMap(const nlohmann::json& meta, internal::JsonReader& reader,
                 std::vector<TimeMapKnot>& out) {
  if (!reader.Ok() || !meta.contains("time_map")) return;
  const nlohmann::json& map = meta["time_map"];
  const bool shaped = map.is_object() && map.contains("show_s") && map.contains("video_frame") &&
                      map["show_s"].is_array() && map["video_frame"].is_array() &&
                      map["show_s"].size() == map["video_frame"].size();
  if (!shaped) {
    reader.Fail("field 'time_map' is not {show_s: [...], video_frame: [...]} of one length");
    return;
  }
  for (std::size_t i = 0; i < map["show_s"].size(); ++i) {
    const auto& t = map["show_s"][i];
    const auto& f = map["video_frame"][i];
    if (!t.is_number() || !f.is_number()) {
      reader.Fail("field 'time_map' holds a value that is not a number");
      return;
    }
    out.push_back({t.get<double>(), f.get<double>()});
  }
}

}  // namespace

Expected<void> SaveShowPlan(const ShowPlan& plan, const fs::path& dir, const Progress& progress) {
  if (auto ok = plan.Validate(); !ok) {
    return tl::unexpected(
        ok.error().WithContext("cannot save the show plan to '" + dir.string() + "'"));
  }
  nlohmann::json matrix = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    matrix.push_back(
        {plan.image_to_world(r, 0), plan.image_to_world(r, 1), plan.image_to_world(r, 2)});
  }
  nlohmann::json extra = {{"metres_per_pixel", plan.metres_per_pixel},
                          {"image_to_world", matrix},
                          {"required_extra_drones", plan.required_extra_drones}};
  if (!plan.time_map.empty()) {
    nlohmann::json show_s = nlohmann::json::array();
    nlohmann::json frames = nlohmann::json::array();
    for (const TimeMapKnot& k : plan.time_map) {
      show_s.push_back(k.show_s);
      frames.push_back(k.video_frame);
    }
    extra["time_map"] = {{"show_s", show_s}, {"video_frame", frames}};
  }
  return internal::SaveShowArtifact(plan.show, dir, kFormat, extra, progress);
}

Expected<std::vector<TimeMapKnot>> LoadTimeMap(const fs::path& dir) {
  const fs::path file = dir / "show.json";
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  const nlohmann::json meta = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (meta.is_discarded() || !meta.is_object()) {
    return MakeError(ErrorCode::kCorruptData, "'" + file.string() + "' is not a JSON object");
  }
  internal::JsonReader reader(meta, file.string());
  std::vector<TimeMapKnot> map;
  ReadTimeMap(meta, reader, map);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  return map;
}

Expected<ShowPlan> LoadShowPlan(const fs::path& dir, const Progress& progress) {
  auto loaded = internal::LoadShowArtifact(dir, kFormat, progress.Sub(0.0, kShowShare));
  if (!loaded) return tl::unexpected(loaded.error());
  ShowPlan plan;
  internal::JsonReader reader(loaded->meta, loaded->meta_file);
  plan.metres_per_pixel = reader.Double("metres_per_pixel", 0.0);
  plan.required_extra_drones = reader.Int("required_extra_drones", 0);
  const nlohmann::json* matrix = reader.Member("image_to_world");
  if (reader.Ok()) {
    bool shaped = matrix->is_array() && matrix->size() == 3;
    for (std::size_t r = 0; shaped && r < 3; ++r) {
      const nlohmann::json& row = (*matrix)[r];
      shaped = row.is_array() && row.size() == 3;
      for (std::size_t c = 0; shaped && c < 3; ++c) {
        shaped = row[c].is_number() && std::isfinite(row[c].get<double>());
        if (shaped) {
          plan.image_to_world(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
              row[c].get<double>();
        }
      }
    }
    if (!shaped) reader.Fail("field 'image_to_world' is not 3 rows of 3 finite numbers");
  }
  ReadTimeMap(loaded->meta, reader, plan.time_map);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  plan.show = std::move(loaded->show);
  if (auto ok = plan.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(loaded->meta_file, ok.error()));
  }
  progress.Report(1.0, "show plan loaded");
  return plan;
}

}  // namespace swan
