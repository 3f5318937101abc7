#include "core/model/show_plan.h"

#include <cmath>
#include <nlohmann/json.hpp>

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
  return {};
}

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
  const nlohmann::json extra = {{"metres_per_pixel", plan.metres_per_pixel},
                                {"image_to_world", matrix},
                                {"required_extra_drones", plan.required_extra_drones}};
  return internal::SaveShowArtifact(plan.show, dir, kFormat, extra, progress);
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
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  plan.show = std::move(loaded->show);
  if (auto ok = plan.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(loaded->meta_file, ok.error()));
  }
  progress.Report(1.0, "show plan loaded");
  return plan;
}

}  // namespace swan
