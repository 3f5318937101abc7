#include "core/export/export.h"
#include "core/model/vehicle_preset.h"
#include "core/safety/verify/verify.h"

namespace swan::export_ {
namespace {

Expected<CertificateLimits> LimitsOf(const Show& show) {
  auto preset = FindVehiclePreset(show.vehicle_preset);
  if (!preset) return tl::unexpected(preset.error().WithContext("export verification"));
  CertificateLimits limits = safety::LimitsFor(*preset);
  limits.geofence_min_m -= Eigen::Vector3d::Constant(kFloatNoiseM);
  limits.geofence_max_m += Eigen::Vector3d::Constant(kFloatNoiseM);
  return limits;
}

}  // namespace

Verifier DefaultVerifier() {
  Verifier verifier;
  verifier.show = [](const Show& decoded, const Progress& progress) -> Expected<SafetyCertificate> {
    auto limits = LimitsOf(decoded);
    if (!limits) return tl::unexpected(limits.error());
    safety::VerifyOptions options;
    options.method =
        "continuous-time, decoded exported trajectories (float32 jumps <= 0.1 mm closed, geofence "
        "+0.1 mm)";
    return safety::VerifyShow(decoded, *limits, options, progress);
  };
  verifier.samples = [](const Show& decoded, const std::vector<Eigen::Matrix3Xd>& positions,
                        double t0_s, double dt_s,
                        const Progress& progress) -> Expected<SafetyCertificate> {
    auto limits = LimitsOf(decoded);
    if (!limits) return tl::unexpected(limits.error());
    safety::VerifyOptions options;
    options.method = "decoded csv samples, straight lines between samples";
    return safety::VerifySamples(positions, t0_s, dt_s, *limits, options, progress);
  };
  return verifier;
}

}  // namespace swan::export_
