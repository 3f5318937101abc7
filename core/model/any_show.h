// Loading a show artifact folder of either kind (a ShowPlan or a SafeShow), told apart by the
// "format" of its show.json: what `swan render`, `swan verify` and other tools take as input.
#pragma once

#include <filesystem>
#include <string>

#include "core/common/error.h"
#include "core/model/show.h"

namespace swan {

// The file that marks a show artifact folder.
inline constexpr const char* kShowArtifactFile = "show.json";

struct AnyShow {
  Show show;
  bool is_plan = false;  // a ShowPlan (the planner's reference) rather than a SafeShow
  std::string kind;      // "show plan" or "safe show", for messages
};

// kNotFound without show.json; kCorruptData naming the file for a missing or unknown format;
// the loaders' errors otherwise.
[[nodiscard]] Expected<AnyShow> LoadAnyShow(const std::filesystem::path& dir);

}  // namespace swan
