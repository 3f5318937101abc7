#include "core/model/safe_show.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/model/artifact_io.h"
#include "core/model/show_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-safe-show";
constexpr double kShowShare = 0.95;
// No vehicle controller runs faster; a larger value is corruption.
constexpr double kMaxControlRateHz = 1.0e4;

}  // namespace

Expected<void> SafeShow::Validate() const {
  if (auto ok = show.Validate(); !ok) return ok;
  if (!std::isfinite(control_rate_hz) || control_rate_hz <= 0.0) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "the control rate " + std::to_string(control_rate_hz) + " Hz is not a positive number");
  }
  return {};
}

Expected<void> SaveSafeShow(const SafeShow& safe, const fs::path& dir, const Progress& progress) {
  if (auto ok = safe.Validate(); !ok) {
    return tl::unexpected(
        ok.error().WithContext("cannot save the safe show to '" + dir.string() + "'"));
  }
  const nlohmann::json extra = {{"control_rate_hz", safe.control_rate_hz}};
  return internal::SaveShowArtifact(safe.show, dir, kFormat, extra, progress);
}

Expected<SafeShow> LoadSafeShow(const fs::path& dir, const Progress& progress) {
  auto loaded = internal::LoadShowArtifact(dir, kFormat, progress.Sub(0.0, kShowShare));
  if (!loaded) return tl::unexpected(loaded.error());
  SafeShow safe;
  internal::JsonReader reader(loaded->meta, loaded->meta_file);
  safe.control_rate_hz = reader.Double("control_rate_hz", 0.0, kMaxControlRateHz);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  safe.show = std::move(loaded->show);
  if (auto ok = safe.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(loaded->meta_file, ok.error()));
  }
  progress.Report(1.0, "safe show loaded");
  return safe;
}

}  // namespace swan
