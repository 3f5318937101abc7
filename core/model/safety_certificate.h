// The safety certificate of DESIGN.md §5: what was checked, on which trajectories, against which
// limits, with the worst case of each check (which drone, which pair, when) and the verdict.
// It is computed on the trajectories that will actually fly (the exported polynomials), and a
// show whose certificate did not pass is never exported silently.
//
// Units: metres, seconds, m/s, m/s^2; positions in the world frame (z up).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/progress.h"

namespace swan {

struct CertificateLimits {
  // The exclusion ellipsoid around each drone that no other drone's centre may enter (the
  // downwash envelope): semi-axes in x and y, and in z.
  double envelope_radius_xy_m = 0.0;
  double envelope_radius_z_m = 0.0;
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  // The flight volume (geofence) as an axis-aligned box.
  Eigen::Vector3d geofence_min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d geofence_max_m = Eigen::Vector3d::Zero();
};

// The worst case of one check over all drones (and pairs) and over continuous show time.
struct Extreme {
  // +infinity when nothing was measured (e.g. a pair distance with fewer than two drones);
  // JSON stores that as null.
  double value = 0.0;
  int drone = -1;        // -1 when nothing was measured
  int other_drone = -1;  // the second drone of a pair; -1 for single-drone checks
  double time_s = 0.0;
};

struct SafetyCertificate {
  CertificateLimits limits;
  // min over pairs (i, j) and time of ||diag(1/r_xy, 1/r_xy, 1/r_z) (p_i - p_j)||, the centre
  // distance normalised by the envelope: >= 1 means no drone entered another's envelope.
  Extreme min_envelope_distance;
  Extreme max_speed_mps;
  Extreme max_accel_mps2;
  // min over drones and time of the distance from the drone to the nearest geofence face;
  // negative when it left the volume.
  Extreme min_geofence_margin_m;
  bool passed = false;
  // How the extremes were obtained, e.g. "continuous-time, exported polynomials".
  std::string method;
  // TrajectoriesHash (show.h) of the certified trajectories.
  std::string trajectories_hash;
  Diagnostics diagnostics;

  // kInvalidArgument naming the field: non-positive or non-finite limits, an empty geofence,
  // a NaN extreme, a drone index below -1 or a non-finite time.
  [[nodiscard]] Expected<void> Validate() const;
};

// nlohmann/json conversion (from_json throws nlohmann::json exceptions on malformed input, as
// nlohmann's own conversions do; LoadSafetyCertificate catches them). to_json writes "format":
// "swan-safety-certificate" and "version": 1 along with the fields.
void to_json(nlohmann::json& j, const CertificateLimits& limits);
void from_json(const nlohmann::json& j, CertificateLimits& limits);
void to_json(nlohmann::json& j, const Extreme& extreme);
void from_json(const nlohmann::json& j, Extreme& extreme);
void to_json(nlohmann::json& j, const SafetyCertificate& certificate);
void from_json(const nlohmann::json& j, SafetyCertificate& certificate);

// Writes `dir`/safety_certificate.json. kInvalidArgument if `certificate` fails Validate(); kIo;
// kCancelled.
Expected<void> SaveSafetyCertificate(const SafetyCertificate& certificate,
                                     const std::filesystem::path& dir,
                                     const Progress& progress = {});

// Reads and validates `dir`/safety_certificate.json. kNotFound if missing; kCorruptData naming
// the file for malformed JSON, a wrong format or version, missing fields or invalid values.
Expected<SafetyCertificate> LoadSafetyCertificate(const std::filesystem::path& dir,
                                                  const Progress& progress = {});

}  // namespace swan
