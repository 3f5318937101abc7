#include "core/model/any_show.h"

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/model/safe_show.h"
#include "core/model/show_plan.h"

namespace swan {
namespace {

constexpr const char* kPlanFormat = "swan-show-plan";
constexpr const char* kSafeShowFormat = "swan-safe-show";

}  // namespace

Expected<AnyShow> LoadAnyShow(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / kShowArtifactFile;
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  const nlohmann::json meta = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!meta.is_object() || !meta.contains("format") || !meta["format"].is_string()) {
    return MakeError(ErrorCode::kCorruptData,
                     "'" + file.string() + "' is not a show artifact (no format)");
  }
  const std::string format = meta["format"].get<std::string>();
  AnyShow out;
  if (format == kPlanFormat) {
    auto plan = LoadShowPlan(dir);
    if (!plan) return tl::unexpected(plan.error());
    out.show = std::move(plan->show);
    out.is_plan = true;
    out.kind = "show plan";
  } else if (format == kSafeShowFormat) {
    auto safe = LoadSafeShow(dir);
    if (!safe) return tl::unexpected(safe.error());
    out.show = std::move(safe->show);
    out.kind = "safe show";
  } else {
    return MakeError(ErrorCode::kCorruptData, "'" + file.string() + "' has format \"" + format +
                                                  "\"; expected " + kPlanFormat + " or " +
                                                  kSafeShowFormat);
  }
  return out;
}

}  // namespace swan
