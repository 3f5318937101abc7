#include "core/model/safety_certificate.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/model/artifact_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-safety-certificate";
constexpr int kVersion = 1;
constexpr char kFile[] = "safety_certificate.json";

nlohmann::json VectorToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d VectorFromJson(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) {
    throw nlohmann::json::type_error::create(302, "a 3-vector must be an array of 3 numbers", &j);
  }
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

Expected<void> ValidateExtreme(const Extreme& e, const char* name) {
  if (std::isnan(e.value) || e.drone < -1 || e.other_drone < -1 || !std::isfinite(e.time_s)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string("the certificate's ") + name +
                         " has a NaN value, a drone index below -1 or a non-finite time");
  }
  return {};
}

}  // namespace

Expected<void> SafetyCertificate::Validate() const {
  if (!PositiveFinite(limits.envelope_radius_xy_m) || !PositiveFinite(limits.envelope_radius_z_m) ||
      !PositiveFinite(limits.max_speed_mps) || !PositiveFinite(limits.max_accel_mps2)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the certificate's envelope radii, speed and acceleration limits must be "
                     "positive numbers");
  }
  if (!limits.geofence_min_m.allFinite() || !limits.geofence_max_m.allFinite() ||
      !(limits.geofence_min_m.array() < limits.geofence_max_m.array()).all()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the certificate's geofence minimum corner must lie below its maximum corner "
                     "on every axis");
  }
  for (const auto& [extreme, name] :
       {std::pair{&min_envelope_distance, "min_envelope_distance"},
        std::pair{&max_speed_mps, "max_speed_mps"}, std::pair{&max_accel_mps2, "max_accel_mps2"},
        std::pair{&min_geofence_margin_m, "min_geofence_margin_m"}}) {
    if (auto ok = ValidateExtreme(*extreme, name); !ok) return ok;
  }
  return {};
}

void to_json(nlohmann::json& j, const CertificateLimits& limits) {
  j = {{"envelope_radius_xy_m", limits.envelope_radius_xy_m},
       {"envelope_radius_z_m", limits.envelope_radius_z_m},
       {"max_speed_mps", limits.max_speed_mps},
       {"max_accel_mps2", limits.max_accel_mps2},
       {"geofence_min_m", VectorToJson(limits.geofence_min_m)},
       {"geofence_max_m", VectorToJson(limits.geofence_max_m)}};
}

void from_json(const nlohmann::json& j, CertificateLimits& limits) {
  limits.envelope_radius_xy_m = j.at("envelope_radius_xy_m").get<double>();
  limits.envelope_radius_z_m = j.at("envelope_radius_z_m").get<double>();
  limits.max_speed_mps = j.at("max_speed_mps").get<double>();
  limits.max_accel_mps2 = j.at("max_accel_mps2").get<double>();
  limits.geofence_min_m = VectorFromJson(j.at("geofence_min_m"));
  limits.geofence_max_m = VectorFromJson(j.at("geofence_max_m"));
}

void to_json(nlohmann::json& j, const Extreme& extreme) {
  // JSON has no infinity; null stands for "nothing measured" (+infinity).
  j = {{"value", std::isfinite(extreme.value) ? nlohmann::json(extreme.value) : nlohmann::json()},
       {"drone", extreme.drone},
       {"other_drone", extreme.other_drone},
       {"time_s", extreme.time_s}};
}

void from_json(const nlohmann::json& j, Extreme& extreme) {
  const nlohmann::json& value = j.at("value");
  extreme.value = value.is_null() ? std::numeric_limits<double>::infinity() : value.get<double>();
  extreme.drone = j.at("drone").get<int>();
  extreme.other_drone = j.at("other_drone").get<int>();
  extreme.time_s = j.at("time_s").get<double>();
}

void to_json(nlohmann::json& j, const SafetyCertificate& certificate) {
  j = {{"format", kFormat},
       {"version", kVersion},
       {"passed", certificate.passed},
       {"method", certificate.method},
       {"trajectories_hash", certificate.trajectories_hash},
       {"limits", certificate.limits},
       {"min_envelope_distance", certificate.min_envelope_distance},
       {"max_speed_mps", certificate.max_speed_mps},
       {"max_accel_mps2", certificate.max_accel_mps2},
       {"min_geofence_margin_m", certificate.min_geofence_margin_m},
       {"diagnostics", certificate.diagnostics}};
}

void from_json(const nlohmann::json& j, SafetyCertificate& certificate) {
  certificate.passed = j.at("passed").get<bool>();
  certificate.method = j.at("method").get<std::string>();
  certificate.trajectories_hash = j.at("trajectories_hash").get<std::string>();
  certificate.limits = j.at("limits").get<CertificateLimits>();
  certificate.min_envelope_distance = j.at("min_envelope_distance").get<Extreme>();
  certificate.max_speed_mps = j.at("max_speed_mps").get<Extreme>();
  certificate.max_accel_mps2 = j.at("max_accel_mps2").get<Extreme>();
  certificate.min_geofence_margin_m = j.at("min_geofence_margin_m").get<Extreme>();
  certificate.diagnostics = j.at("diagnostics").get<Diagnostics>();
}

Expected<void> SaveSafetyCertificate(const SafetyCertificate& certificate, const fs::path& dir,
                                     const Progress& progress) {
  if (auto ok = certificate.Validate(); !ok) {
    return tl::unexpected(
        ok.error().WithContext("cannot save the safety certificate to '" + dir.string() + "'"));
  }
  if (auto ok = internal::CheckCancelled(progress); !ok) return ok;
  if (auto ok = internal::WriteJsonFile(dir / kFile, nlohmann::json(certificate)); !ok) return ok;
  progress.Report(1.0, "safety certificate saved");
  return {};
}

Expected<SafetyCertificate> LoadSafetyCertificate(const fs::path& dir, const Progress& progress) {
  if (auto ok = internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path file = dir / kFile;
  auto json = internal::ReadJsonFile(file);
  if (!json) return tl::unexpected(json.error());
  internal::JsonReader reader(*json, file);
  reader.ExpectFormat(kFormat, kVersion);
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  SafetyCertificate certificate;
  try {
    certificate = json->get<SafetyCertificate>();
  } catch (const nlohmann::json::exception& e) {
    return tl::unexpected(internal::CorruptFile(file, e.what()));
  }
  if (auto ok = certificate.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(file, ok.error()));
  }
  progress.Report(1.0, "safety certificate loaded");
  return certificate;
}

}  // namespace swan
