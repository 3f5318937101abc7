#include "core/export/export.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "core/export/crazyflie_format.h"
#include "core/export/light_program.h"
#include "tests/core/export/export_test_show.h"
#include "tests/support/temp_dir.h"

namespace swan::export_ {
namespace {

// A verifier that passes everything and remembers what it was shown.
struct RecordingVerifier {
  std::vector<Show> shows;
  int sample_calls = 0;
  bool pass = true;

  static SafetyCertificate Certificate(bool passed) {
    SafetyCertificate c;
    c.limits.envelope_radius_xy_m = 0.1;
    c.limits.envelope_radius_z_m = 0.3;
    c.limits.max_speed_mps = 2.0;
    c.limits.max_accel_mps2 = 3.0;
    c.limits.geofence_min_m = Eigen::Vector3d(-10, -10, 0);
    c.limits.geofence_max_m = Eigen::Vector3d(10, 10, 5);
    c.min_envelope_distance = {passed ? 3.0 : 0.5, 1, 2, 12.5};
    c.max_speed_mps = {0.5, 0, -1, 3.0};
    c.max_accel_mps2 = {0.5, 0, -1, 3.0};
    c.min_geofence_margin_m = {0.0, 0, -1, 0.0};
    c.passed = passed;
    c.method = "test";
    return c;
  }

  Verifier Make() {
    Verifier v;
    v.show = [this](const Show& show, const Progress&) -> Expected<SafetyCertificate> {
      shows.push_back(show);
      return Certificate(pass);
    };
    v.samples = [this](const Show& show, const std::vector<Eigen::Matrix3Xd>& positions, double,
                       double dt, const Progress&) -> Expected<SafetyCertificate> {
      ++sample_calls;
      EXPECT_GT(dt, 0.0);
      EXPECT_EQ(positions.front().cols(), show.DroneCount());
      return Certificate(pass);
    };
    return v;
  }
};

std::map<std::string, std::string> FilesOf(const ExportResult& result) {
  std::map<std::string, std::string> files;
  for (const ExportFile& f : result.files) files[f.path] = f.bytes;
  return files;
}

std::span<const std::uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

class ExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    safe_ = new SafeShow(testing::MakeTestSafeShow({.drones = 4}));
    verifier_ = new RecordingVerifier();
    auto result = ExportShow(*safe_, kAllExportFormats, ExportParams{}, verifier_->Make());
    ASSERT_TRUE(result) << result.error().message;
    result_ = new ExportResult(std::move(*result));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete verifier_;
    delete safe_;
  }
  static SafeShow* safe_;
  static RecordingVerifier* verifier_;
  static ExportResult* result_;
};
SafeShow* ExportTest::safe_ = nullptr;
RecordingVerifier* ExportTest::verifier_ = nullptr;
ExportResult* ExportTest::result_ = nullptr;

TEST_F(ExportTest, WritesEveryFormatWithItsCertificate) {
  const auto files = FilesOf(*result_);
  for (const char* path : {"crazyflie/manifest.json", "crazyflie/drone_0000/trajectory.bin",
                           "crazyflie/drone_0003/lights.bin", "crazyflie/drone_0003/leds.csv",
                           "crazyflie/safety_certificate.json", "crazyswarm2/drone_0002.csv",
                           "crazyswarm2/crazyflies.yaml", "crazyswarm2/safety_certificate.json",
                           "skyc/show.skyc", "skyc/safety_certificate.json", "csv/drone_0001.csv",
                           "csv/manifest.json", "csv/safety_certificate.json"}) {
    EXPECT_TRUE(files.count(path)) << path;
  }
  ASSERT_EQ(result_->formats.size(), 4u);
  for (const FormatSummary& f : result_->formats) {
    EXPECT_TRUE(f.certificate.passed);
    EXPECT_LE(f.max_fit_error_m, ExportParams{}.max_fit_error_m) << ExportFormatName(f.format);
    EXPECT_GT(f.total_bytes, 0u);
  }
  // Three path formats went to the show verifier, the csv samples to the sample verifier.
  EXPECT_EQ(verifier_->shows.size(), 3u);
  EXPECT_EQ(verifier_->sample_calls, 1);
  EXPECT_EQ(result_->Summary()["formats"].size(), 4u);
}

TEST_F(ExportTest, TheVerifierSeesTheDecodedTrajectoriesNotTheOriginals) {
  ASSERT_FALSE(verifier_->shows.empty());
  const Show& decoded = verifier_->shows.front();  // crazyflie
  ASSERT_EQ(decoded.DroneCount(), 4);
  EXPECT_EQ(decoded.drones[0].path.Degree(), 7);
  EXPECT_NE(TrajectoriesHash(decoded), TrajectoriesHash(safe_->show));
  EXPECT_EQ(decoded.drones[2].phases.size(), safe_->show.drones[2].phases.size());
}

TEST_F(ExportTest, CrazyflieFilesDecodeWithinTheFitBoundAtFirmwareTime) {
  const auto files = FilesOf(*result_);
  const auto manifest = nlohmann::json::parse(files.at("crazyflie/manifest.json"));
  ASSERT_EQ(manifest["drones"].size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const auto& d = manifest["drones"][static_cast<std::size_t>(k)];
    const std::string& bytes = files.at("crazyflie/" + d["trajectory"].get<std::string>());
    const bool compressed = d["encoding"] == "compressed";
    EXPECT_EQ(compressed, d["pieces"].get<int>() > kMaxPoly4dPieces);
    EXPECT_LE(bytes.size(), kTrajectoryMemoryBytes - kCrcPrefixBytes);
    auto path = DecodeCrazyflieTrajectory(Bytes(bytes), compressed, d["start_time_s"], 24.0);
    ASSERT_TRUE(path) << path.error().message;
    const PiecewisePolynomial& original = safe_->show.drones[static_cast<std::size_t>(k)].path;
    for (double t = 0.0; t <= 24.0; t += 0.01) {
      EXPECT_LE((path->Evaluate(t) - original.Evaluate(t)).norm(), ExportParams{}.max_fit_error_m)
          << "drone " << k << " t = " << t;
    }
    auto leds =
        DecodeLightProgram(Bytes(files.at("crazyflie/" + d["light_program"].get<std::string>())));
    ASSERT_TRUE(leds);
    EXPECT_LE(
        MaxColourError(*leds, safe_->show.drones[static_cast<std::size_t>(k)].leds, 24.0).levels,
        ExportParams{}.led_tolerance_levels + 1);
  }
}

TEST_F(ExportTest, SkycHoldsBezierPointsRelativeToTakeoffTimeAndAbsoluteLights) {
  const auto files = FilesOf(*result_);
  auto drones = DecodeSkyc(Bytes(files.at("skyc/show.skyc")), 24.0);
  ASSERT_TRUE(drones) << drones.error().message;
  ASSERT_EQ(drones->size(), 4u);
  const DroneTrack& original = safe_->show.drones[3];
  for (double t : {0.0, 3.0, 7.5, 12.0, 20.0, 24.0}) {
    EXPECT_LE(((*drones)[3].path.Evaluate(t) - original.path.Evaluate(t)).norm(),
              ExportParams{}.max_fit_error_m)
        << t;
  }
  EXPECT_LE(MaxColourError((*drones)[3].leds, original.leds, 24.0).levels,
            ExportParams{}.led_tolerance_levels + 1);
  EXPECT_EQ((*drones)[3].home_m, original.pad_m);
}

TEST_F(ExportTest, Crazyswarm2CsvHas33ColumnsAndTheYamlListsEveryRobot) {
  const auto files = FilesOf(*result_);
  const std::string& csv = files.at("crazyswarm2/drone_0000.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 32);
  EXPECT_EQ(header.substr(0, 14), "duration,x^0,x");
  const std::string& yaml = files.at("crazyswarm2/crazyflies.yaml");
  EXPECT_NE(yaml.find("uri: radio://0/80/2M/E7E7E7E703"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("initial_position: [1.0000, 1.0000, 0.0000]"), std::string::npos) << yaml;
}

TEST_F(ExportTest, WriteExportPutsEveryFileAndTheSummaryOnDisk) {
  swan::testing::TempDir dir;
  ASSERT_TRUE(WriteExport(*result_, dir.Path()));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "export.json"));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "skyc" / "show.skyc"));
  EXPECT_EQ(std::filesystem::file_size(dir.Path() / "crazyflie/drone_0001/trajectory.bin"),
            FilesOf(*result_).at("crazyflie/drone_0001/trajectory.bin").size());
}

TEST(ExportFailClosedTest, AFailingCertificateWritesNothingAndNamesTheDrones) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 3});
  RecordingVerifier verifier;
  verifier.pass = false;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyflie};
  auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(result.error().message.find("drone_0001 and drone_0002 at t = 12.50 s"),
            std::string::npos)
      << result.error().message;
}

TEST(ExportFailClosedTest, AMissingVerifierFailsTheExport) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 2});
  Verifier none;
  none.show = [](const Show&, const Progress&) -> Expected<SafetyCertificate> {
    return MakeError(ErrorCode::kUnavailable, "no verifier");
  };
  const std::array<ExportFormat, 1> formats = {ExportFormat::kSkyc};
  EXPECT_FALSE(ExportShow(safe, formats, ExportParams{}, none));
}

TEST(ExportMemoryLimitTest, AShowTooLongForTheTrajectoryMemoryFailsSayingWhatToChange) {
  // 300 s of fast swaying: hundreds of segments, more than 4 KB in either encoding.
  const SafeShow safe = testing::MakeTestSafeShow(
      {.drones = 1, .duration_s = 600.0, .sway_radius_m = 0.5, .sway_period_s = 2.0});
  RecordingVerifier verifier;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyflie};
  auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(result.error().message.find("drone_0000 needs"), std::string::npos)
      << result.error().message;
  EXPECT_NE(result.error().message.find("max_fit_error_m"), std::string::npos);
  // The sampled csv format has no memory limit.
  const std::array<ExportFormat, 1> csv = {ExportFormat::kCsv};
  EXPECT_TRUE(ExportShow(safe, csv, ExportParams{}, verifier.Make()));
}

TEST(ExportMemoryLimitTest, ShortShowsUsePoly4dAndLongerOnesTheCompressedFormat) {
  RecordingVerifier verifier;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyflie};
  const auto encoding_of = [&](double duration_s) {
    const SafeShow safe = testing::MakeTestSafeShow(
        {.drones = 1, .duration_s = duration_s, .sway_radius_m = 0.5, .sway_period_s = 2.0});
    auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
    EXPECT_TRUE(result) << result.error().message;
    if (!result) return std::string();
    return nlohmann::json::parse(
               FilesOf(*result).at("crazyflie/manifest.json"))["drones"][0]["encoding"]
        .get<std::string>();
  };
  EXPECT_EQ(encoding_of(12.0), "poly4d");
  EXPECT_EQ(encoding_of(120.0), "compressed");
}

TEST(ExportMemoryLimitTest, CompressedShowsFarFromTheOriginExportDespiteFloat32Jumps) {
  // 44 m from the origin the firmware's float32 Bezier-to-polynomial conversion makes the pieces
  // of a compressed trajectory meet only to 0.8 mm (measured); that is what it flies, not an
  // encoder fault, and the export must not refuse it.
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 1,
                                                   .duration_s = 120.0,
                                                   .sway_radius_m = 0.5,
                                                   .sway_period_s = 2.0,
                                                   .pad_origin_m = Eigen::Vector3d(-31, 31, 0)});
  RecordingVerifier verifier;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyflie};
  auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_EQ(
      nlohmann::json::parse(FilesOf(*result).at("crazyflie/manifest.json"))["drones"][0]["encoding"]
          .get<std::string>(),
      "compressed");
  EXPECT_LE(result->formats[0].max_fit_error_m, ExportParams{}.max_fit_error_m);
}

TEST(ExportFitBoundTest, ATighterBoundGivesSmallerErrorsAndMorePieces) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 1, .duration_s = 30.0});
  RecordingVerifier verifier;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyswarm2};
  ExportParams loose;
  loose.max_fit_error_m = 0.05;
  ExportParams tight;
  tight.max_fit_error_m = 0.003;
  auto a = ExportShow(safe, formats, loose, verifier.Make());
  auto b = ExportShow(safe, formats, tight, verifier.Make());
  ASSERT_TRUE(a && b);
  EXPECT_LE(a->formats[0].max_fit_error_m, 0.05);
  EXPECT_LE(b->formats[0].max_fit_error_m, 0.003);
  const auto pieces = [](const ExportResult& r) {
    const std::string& csv = FilesOf(r).at("crazyswarm2/drone_0000.csv");
    return std::count(csv.begin(), csv.end(), '\n') - 1;
  };
  EXPECT_GT(pieces(*b), pieces(*a));
  ExportParams impossible;
  impossible.max_fit_error_m = 0.001;
  EXPECT_FALSE(ExportShow(safe, formats, impossible, verifier.Make()));
}

// A Crazyswarm2 row: duration then 8 coefficients per axis (x, y, z, yaw), the constant term of
// x set to `x0`.
std::string Crazyswarm2Row(double x0, int extra_columns = 0) {
  std::string row = "1.0," + std::to_string(x0);
  for (int i = 2; i < 33 + extra_columns; ++i) row += ",0";
  return row + "\n";
}

TEST(CsvDecodeTest, Crazyswarm2RowsNeedExactly33NumbersAndErrorsGiveTheLineAndColumn) {
  const std::string header = "Duration,x^0,...\n";
  auto ok =
      DecodeCrazyswarm2Csv(header + Crazyswarm2Row(1.5) + "\r\n" + Crazyswarm2Row(1.5), 0.0, 2.0);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_NEAR(ok->Evaluate(0.5).x(), 1.5, 1e-6);
  auto wide = DecodeCrazyswarm2Csv(header + Crazyswarm2Row(1.5, 1), 0.0, 1.0);
  ASSERT_FALSE(wide);
  EXPECT_EQ(wide.error().message, "Crazyswarm2 CSV line 2 has more than 33 columns");
  auto narrow = DecodeCrazyswarm2Csv(header + "1.0,2.0\n", 0.0, 1.0);
  ASSERT_FALSE(narrow);
  EXPECT_EQ(narrow.error().message, "Crazyswarm2 CSV line 2 has fewer than 33 columns");
  std::string bad = Crazyswarm2Row(1.5);
  bad.replace(bad.find(",0"), 2, ",x");
  auto nan = DecodeCrazyswarm2Csv(header + Crazyswarm2Row(1.5) + bad, 0.0, 2.0);
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().message, "Crazyswarm2 CSV line 3 column 3 is not a number");
}

TEST(CsvDecodeTest, SampleCsvNeedsItsHeaderIncreasingTimesAndByteColours) {
  auto ok = DecodeSampleCsv("t,x,y,z,r,g,b\n0,1,2,3,255,0,0\n\n0.5,1,2,3.5,0,255,0\n");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->leds.keyframes.size(), 2u);
  EXPECT_EQ(DecodeSampleCsv("time,x,y,z,r,g,b\n0,1,2,3,0,0,0\n").error().message,
            "CSV: expected the header t,x,y,z,r,g,b");
  EXPECT_EQ(DecodeSampleCsv("t,x,y,z,r,g,b\n0,1,2,3,0,0,0\n0,1,2,3,0,0,0\n").error().message,
            "CSV line 3: times must increase");
  EXPECT_EQ(DecodeSampleCsv("t,x,y,z,r,g,b\n0,1,2,3,0,0,0,9\n").error().message,
            "CSV line 2 has more than 7 columns");
  EXPECT_EQ(DecodeSampleCsv("t,x,y,z,r,g,b\n0,1,2,3,0,0.5,0\n1,1,2,3,0,0,0\n").error().message,
            "CSV line 2: colours are integers in [0, 255]");
}

TEST(ExportDeterminismTest, TheSameShowGivesTheSameBytes) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 3});
  RecordingVerifier verifier;
  auto a = ExportShow(safe, kAllExportFormats, ExportParams{}, verifier.Make());
  auto b = ExportShow(safe, kAllExportFormats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(FilesOf(*a), FilesOf(*b));
}

}  // namespace
}  // namespace swan::export_
