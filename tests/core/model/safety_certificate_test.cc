#include "core/model/safety_certificate.h"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

SafetyCertificate TestCertificate() {
  SafetyCertificate c;
  c.limits.envelope_radius_xy_m = 0.15;
  c.limits.envelope_radius_z_m = 0.45;
  c.limits.max_speed_mps = 1.73;
  c.limits.max_accel_mps2 = 2.83;
  c.limits.geofence_min_m = Eigen::Vector3d(-3.5, -3.5, 0.0);
  c.limits.geofence_max_m = Eigen::Vector3d(3.5, 3.5, 2.0);
  c.min_envelope_distance = {1.0625, 3, 17, 12.3456789};
  c.max_speed_mps = {1.4, 8, -1, 3.25};
  c.max_accel_mps2 = {2.1, 0, -1, 0.5};
  c.min_geofence_margin_m = {0.21, 44, -1, 20.0};
  c.passed = true;
  c.method = "continuous-time, exported polynomials";
  c.trajectories_hash = "0123456789abcdef0123456789abcdef";
  c.diagnostics.push_back(
      {Severity::kWarning, "safety.close-pair", 3, 12.3456789, "drones 3 and 17 pass close"});
  c.diagnostics.push_back({Severity::kInfo, "safety.summary", std::nullopt, std::nullopt, "ok"});
  return c;
}

void ExpectSameExtreme(const Extreme& a, const Extreme& b) {
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.drone, b.drone);
  EXPECT_EQ(a.other_drone, b.other_drone);
  EXPECT_EQ(a.time_s, b.time_s);
}

void ExpectSameCertificates(const SafetyCertificate& a, const SafetyCertificate& b) {
  EXPECT_EQ(a.limits.envelope_radius_xy_m, b.limits.envelope_radius_xy_m);
  EXPECT_EQ(a.limits.envelope_radius_z_m, b.limits.envelope_radius_z_m);
  EXPECT_EQ(a.limits.max_speed_mps, b.limits.max_speed_mps);
  EXPECT_EQ(a.limits.max_accel_mps2, b.limits.max_accel_mps2);
  EXPECT_EQ(a.limits.geofence_min_m, b.limits.geofence_min_m);
  EXPECT_EQ(a.limits.geofence_max_m, b.limits.geofence_max_m);
  ExpectSameExtreme(a.min_envelope_distance, b.min_envelope_distance);
  ExpectSameExtreme(a.max_speed_mps, b.max_speed_mps);
  ExpectSameExtreme(a.max_accel_mps2, b.max_accel_mps2);
  ExpectSameExtreme(a.min_geofence_margin_m, b.min_geofence_margin_m);
  EXPECT_EQ(a.passed, b.passed);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.trajectories_hash, b.trajectories_hash);
  ASSERT_EQ(a.diagnostics.size(), b.diagnostics.size());
  for (std::size_t i = 0; i < a.diagnostics.size(); ++i) {
    EXPECT_EQ(a.diagnostics[i].ToString(), b.diagnostics[i].ToString());
  }
}

TEST(SafetyCertificate, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const SafetyCertificate certificate = TestCertificate();
  ASSERT_TRUE(SaveSafetyCertificate(certificate, dir.Path()));
  auto loaded = LoadSafetyCertificate(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameCertificates(*loaded, certificate);
}

TEST(SafetyCertificate, StoresAnUnmeasuredExtremeAsNullAndReadsItBackAsInfinity) {
  testing::TempDir dir;
  SafetyCertificate certificate = TestCertificate();
  certificate.min_envelope_distance = {std::numeric_limits<double>::infinity(), -1, -1, 0.0};
  const nlohmann::json json = certificate;
  EXPECT_TRUE(json["min_envelope_distance"]["value"].is_null());
  EXPECT_EQ(json["format"], "swan-safety-certificate");
  ASSERT_TRUE(SaveSafetyCertificate(certificate, dir.Path()));
  auto loaded = LoadSafetyCertificate(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameCertificates(*loaded, certificate);
}

TEST(SafetyCertificate, RejectsATruncatedFileNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveSafetyCertificate(TestCertificate(), dir.Path()));
  testing::TruncateFile(dir / "safety_certificate.json", 0.5);
  EXPECT_TRUE(
      testing::IsCorruptNaming(LoadSafetyCertificate(dir.Path()), "safety_certificate.json"));
}

TEST(SafetyCertificate, RejectsMissingFieldsAndInvalidLimitsNamingTheFile) {
  testing::TempDir dir;
  const fs::path file = dir / "safety_certificate.json";
  nlohmann::json json = TestCertificate();
  json.erase("max_speed_mps");
  ASSERT_TRUE(WriteFileAtomic(file, json.dump()));
  auto missing = LoadSafetyCertificate(dir.Path());
  EXPECT_TRUE(testing::IsCorruptNaming(missing, "safety_certificate.json"));
  EXPECT_TRUE(testing::IsCorruptNaming(missing, "max_speed_mps"));

  json = TestCertificate();
  json["limits"]["geofence_max_m"] = {-5.0, 3.5, 2.0};
  ASSERT_TRUE(WriteFileAtomic(file, json.dump()));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafetyCertificate(dir.Path()), "geofence"));

  json = TestCertificate();
  json["limits"]["geofence_min_m"] = {0.0, 1.0};
  ASSERT_TRUE(WriteFileAtomic(file, json.dump()));
  EXPECT_TRUE(
      testing::IsCorruptNaming(LoadSafetyCertificate(dir.Path()), "safety_certificate.json"));

  json = TestCertificate();
  json["version"] = 7;
  ASSERT_TRUE(WriteFileAtomic(file, json.dump()));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafetyCertificate(dir.Path()), "version"));
}

TEST(SafetyCertificate, RefusesToSaveInvalidLimits) {
  testing::TempDir dir;
  SafetyCertificate certificate = TestCertificate();
  certificate.limits.max_speed_mps = 0.0;
  EXPECT_TRUE(testing::FailsWith(SaveSafetyCertificate(certificate, dir.Path()),
                                 ErrorCode::kInvalidArgument, "limits"));
  EXPECT_TRUE(testing::FailsWith(LoadSafetyCertificate(dir.Path()), ErrorCode::kNotFound,
                                 "safety_certificate.json"));
}

}  // namespace
}  // namespace swan
