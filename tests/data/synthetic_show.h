// Test fixtures built from render/show/synthetic_show.h: the deterministic synthetic show as a
// ShowPlan or a SafeShow, in memory or written as an artifact folder (show.json + .npy files)
// that `swan render` reads. Any test may use them; the same arguments give the same bytes.
#pragma once

#include <filesystem>

#include "core/model/safe_show.h"
#include "core/model/show_plan.h"
#include "render/show/synthetic_show.h"

namespace swan::testing {

// The standard fixture: 120 drones over 24 s, pads 1 m apart (render::SyntheticShowParams'
// defaults). At kFixtureFormationTimeS the formation is up, coloured and partly dark (blinkers,
// a reassigned drone in transition); at kFixtureTakeoffTimeS drones are rising.
inline constexpr double kFixtureFormationTimeS = 12.0;
inline constexpr double kFixtureTakeoffTimeS = 3.0;

// The synthetic show as a ShowPlan (metres_per_pixel 0.01, image_to_world mapping a 1280x720
// image onto the x-z plane). Asserts that the parameters are valid.
ShowPlan SyntheticShowPlan(const render::SyntheticShowParams& params = {});
// The same show as a SafeShow filtered at 8 Hz.
SafeShow SyntheticSafeShow(const render::SyntheticShowParams& params = {});

// Writes SyntheticShowPlan(params) / SyntheticSafeShow(params) to `dir` with SaveShowPlan /
// SaveSafeShow. Asserts on failure (a fixture that cannot be written is a broken test machine).
void WriteSyntheticShowPlan(const std::filesystem::path& dir,
                            const render::SyntheticShowParams& params = {});
void WriteSyntheticSafeShow(const std::filesystem::path& dir,
                            const render::SyntheticShowParams& params = {});

}  // namespace swan::testing
