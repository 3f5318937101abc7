#include "tests/data/synthetic_show.h"

#include <cstdio>
#include <cstdlib>

namespace swan::testing {
namespace {

// The control rate of the paper's Crazyflie model (8 Hz), for the SafeShow fixture.
constexpr double kFixtureControlRateHz = 8.0;
constexpr double kFixtureMetresPerPixel = 0.01;

Show MakeShow(const render::SyntheticShowParams& params) {
  auto show = render::MakeSyntheticShow(params);
  if (!show) {
    std::fprintf(stderr, "synthetic show fixture: %s\n", show.error().message.c_str());
    std::abort();
  }
  return std::move(*show);
}

void Check(const Expected<void>& result, const char* what) {
  if (!result) {
    std::fprintf(stderr, "%s: %s\n", what, result.error().message.c_str());
    std::abort();
  }
}

}  // namespace

ShowPlan SyntheticShowPlan(const render::SyntheticShowParams& params) {
  ShowPlan plan;
  plan.show = MakeShow(params);
  plan.metres_per_pixel = kFixtureMetresPerPixel;
  // u right -> +x, v down -> -z, centred on a 1280 x 720 image, the image's bottom at z = 0.
  plan.image_to_world << kFixtureMetresPerPixel, 0.0, -640.0 * kFixtureMetresPerPixel,  //
      0.0, 0.0, 0.0,                                                                    //
      0.0, -kFixtureMetresPerPixel, 720.0 * kFixtureMetresPerPixel;
  plan.required_extra_drones = 0;
  return plan;
}

SafeShow SyntheticSafeShow(const render::SyntheticShowParams& params) {
  SafeShow safe;
  safe.show = MakeShow(params);
  safe.control_rate_hz = kFixtureControlRateHz;
  return safe;
}

void WriteSyntheticShowPlan(const std::filesystem::path& dir,
                            const render::SyntheticShowParams& params) {
  Check(SaveShowPlan(SyntheticShowPlan(params), dir), "writing the synthetic show plan fixture");
}

void WriteSyntheticSafeShow(const std::filesystem::path& dir,
                            const render::SyntheticShowParams& params) {
  Check(SaveSafeShow(SyntheticSafeShow(params), dir), "writing the synthetic safe show fixture");
}

}  // namespace swan::testing
