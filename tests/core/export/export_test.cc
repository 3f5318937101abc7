#include "core/export/export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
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
    ASSERT_TRUE(result->AllPassed()) << result->Failure()->message;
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
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_TRUE(result->files.empty());
  ASSERT_EQ(result->formats.size(), 1u);
  const FormatSummary& f = result->formats[0];
  EXPECT_FALSE(f.passed);
  EXPECT_NE(f.failure.find("drone_0001 and drone_0002 at t = 12.50 s"), std::string::npos)
      << f.failure;
  ASSERT_EQ(f.failed_drones.size(), 2u);
  EXPECT_EQ(f.failed_drones[0].drone, 1);
  EXPECT_EQ(f.failed_drones[1].drone, 2);
  EXPECT_EQ(f.failed_drones[1].time_s, 12.5);
  ASSERT_TRUE(result->Failure());
  EXPECT_EQ(result->Failure()->code, ErrorCode::kInfeasible);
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

// The compressed format stores control points in whole millimetres: a Bezier whose control
// points each moved by at most 0.5 mm per axis moves by at most sqrt(3) * 0.5 mm (convex hull),
// plus float32 evaluation.
constexpr double kMillimetreQuantisationM = 0.00087 + kFloatNoiseM;

struct ManifestPart {
  std::string file;
  bool compressed = false;
  std::size_t offset = 0;
  std::size_t bytes = 0;
  int pieces = 0;
  int id = 0;
  double start_time_s = 0.0;
  double duration_s = 0.0;
};

std::vector<ManifestPart> PartsOf(const nlohmann::json& drone) {
  std::vector<ManifestPart> parts;
  for (const auto& p : drone["parts"]) {
    parts.push_back(ManifestPart{p["file"].get<std::string>(), p["encoding"] == "compressed",
                                 p["memory_offset_bytes"].get<std::size_t>(),
                                 p["bytes"].get<std::size_t>(), p["pieces"].get<int>(),
                                 p["trajectory_id"].get<int>(), p["start_time_s"].get<double>(),
                                 p["duration_s"].get<double>()});
  }
  return parts;
}

// Exports `safe` in the crazyflie and crazyswarm2 formats (the latter is the whole fit, never
// split) and checks the memory layout of drone 0's parts.
struct SplitExport {
  ExportResult result;
  nlohmann::json drone;
  std::vector<ManifestPart> parts;
};

SplitExport ExportSplit(const SafeShow& safe) {
  RecordingVerifier verifier;
  const std::array<ExportFormat, 2> formats = {ExportFormat::kCrazyflie,
                                               ExportFormat::kCrazyswarm2};
  auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
  EXPECT_TRUE(result) << result.error().message;
  if (!result) return {};
  EXPECT_TRUE(result->AllPassed()) << result->Failure()->message;
  SplitExport out;
  out.result = std::move(*result);
  const auto manifest = nlohmann::json::parse(FilesOf(out.result).at("crazyflie/manifest.json"));
  EXPECT_EQ(manifest["version"], 2);
  out.drone = manifest["drones"][0];
  out.parts = PartsOf(out.drone);
  return out;
}

void ExpectPartsFitTheMemoryBackToBack(const SplitExport& e) {
  const auto files = FilesOf(e.result);
  ASSERT_GT(e.parts.size(), 1u);
  EXPECT_FALSE(e.drone.contains("trajectory"));  // a reader that knows no parts must refuse it
  int pieces = 0;
  double t = e.drone["start_time_s"].get<double>();
  for (std::size_t k = 0; k < e.parts.size(); ++k) {
    const ManifestPart& p = e.parts[k];
    const std::string& bytes = files.at("crazyflie/" + p.file);
    EXPECT_EQ(bytes.size(), p.bytes);
    EXPECT_LE(p.bytes, kMaxPartBytes) << p.file;
    // Its slot: the other one than its neighbours', with the CRC prefix before it.
    EXPECT_EQ(p.offset, (k % 2) * kTrajectorySlotBytes + kCrcPrefixBytes) << p.file;
    EXPECT_EQ(p.id, static_cast<int>(k % 2));
    EXPECT_LE(p.offset + p.bytes, (k % 2 + 1) * kTrajectorySlotBytes) << p.file;
    EXPECT_EQ(p.offset % 4, 0u);
    if (!p.compressed) {
      EXPECT_EQ(p.bytes, static_cast<std::size_t>(p.pieces) * kPoly4dPieceBytes);
      EXPECT_LE(p.pieces, kMaxPartPoly4dPieces);
    }
    EXPECT_NEAR(p.start_time_s, t, 1e-9) << p.file;  // each part starts where the last ended
    t += p.duration_s;
    pieces += p.pieces;
  }
  EXPECT_EQ(pieces, e.drone["pieces"].get<int>());
  EXPECT_NEAR(t, e.drone["start_time_s"].get<double>() + e.drone["duration_s"].get<double>(), 1e-3);
}

// The parts as the firmware flies them, at 100 Hz over the flight window, against `whole`.
double MaxDistanceOfPartsTo(const SplitExport& e, const PiecewisePolynomial& whole,
                            double show_end_s) {
  const auto files = FilesOf(e.result);
  std::vector<CrazyfliePartBytes> parts;
  for (const ManifestPart& p : e.parts) {
    parts.push_back(
        CrazyfliePartBytes{Bytes(files.at("crazyflie/" + p.file)), p.compressed, p.start_time_s});
  }
  auto decoded = DecodeCrazyflieParts(parts, show_end_s);
  EXPECT_TRUE(decoded) << decoded.error().message;
  if (!decoded) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  const double begin = e.drone["start_time_s"].get<double>();
  const double end = begin + e.drone["duration_s"].get<double>();
  for (double t = begin; t <= end; t += 0.01) {
    worst = std::max(worst, (decoded->Evaluate(t) - whole.Evaluate(t)).norm());
  }
  return worst;
}

TEST(ExportPartsTest, AFlightTooLongForTheMemoryIsSplitIntoCompressedPartsThatEachFitIt) {
  // 600 s of fast swaying: hundreds of segments, more than 4 KB in either encoding.
  const SafeShow safe = testing::MakeTestSafeShow(
      {.drones = 1, .duration_s = 600.0, .sway_radius_m = 0.5, .sway_period_s = 2.0});
  const SplitExport e = ExportSplit(safe);
  ASSERT_FALSE(e.parts.empty());
  EXPECT_EQ(e.drone["encoding"], "compressed");
  ExpectPartsFitTheMemoryBackToBack(e);
  EXPECT_GE(e.parts.size(), 3u);  // the double buffer is reused
  EXPECT_EQ(e.result.formats[0].details["multi_part_drones"], 1);
  // Each compressed part starts at the millimetre point where the one before it ends.
  const auto files = FilesOf(e.result);
  for (std::size_t k = 1; k < e.parts.size(); ++k) {
    auto before = DecodeCompressed(Bytes(files.at("crazyflie/" + e.parts[k - 1].file)));
    auto after = DecodeCompressed(Bytes(files.at("crazyflie/" + e.parts[k].file)));
    ASSERT_TRUE(before && after);
    std::array<std::int16_t, 4> end = before->start;
    for (const CompressedSegment& seg : before->segments) {
      for (std::size_t axis = 0; axis < 4; ++axis) {
        if (!seg.points[axis].empty()) end[axis] = seg.points[axis].back();
      }
    }
    EXPECT_EQ(after->start, end) << e.parts[k].file;
  }
  // The parts decode to the whole fit (the unsplit Crazyswarm2 pieces) to the millimetre
  // quantisation, and to the SafeShow path within the fit bound.
  auto whole = DecodeCrazyswarm2Csv(files.at("crazyswarm2/drone_0000.csv"),
                                    e.drone["start_time_s"].get<double>(), 600.0);
  ASSERT_TRUE(whole) << whole.error().message;
  EXPECT_LE(MaxDistanceOfPartsTo(e, *whole, 600.0), kMillimetreQuantisationM);
  EXPECT_LE(MaxDistanceOfPartsTo(e, safe.show.drones[0].path, 600.0),
            ExportParams{}.max_fit_error_m);
  EXPECT_LE(e.result.formats[0].max_fit_error_m, ExportParams{}.max_fit_error_m);
}

TEST(ExportPartsTest, SplitPartsDecodeToTheSamePositionsAsTheWhole) {
  // 40 m from the origin, outside the compressed format's +-32.767 m: raw poly4d parts, the
  // same float32 pieces as the whole (the unsplit Crazyswarm2 trajectory).
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 1,
                                                   .duration_s = 120.0,
                                                   .sway_radius_m = 0.5,
                                                   .sway_period_s = 2.0,
                                                   .pad_origin_m = Eigen::Vector3d(40, -5, 0)});
  const SplitExport e = ExportSplit(safe);
  ASSERT_FALSE(e.parts.empty());
  EXPECT_EQ(e.drone["encoding"], "poly4d");
  ExpectPartsFitTheMemoryBackToBack(e);
  const auto files = FilesOf(e.result);
  auto whole = DecodeCrazyswarm2Csv(files.at("crazyswarm2/drone_0000.csv"),
                                    e.drone["start_time_s"].get<double>(), 120.0);
  ASSERT_TRUE(whole) << whole.error().message;
  EXPECT_LE(MaxDistanceOfPartsTo(e, *whole, 120.0), kFloatNoiseM);
  EXPECT_LE(MaxDistanceOfPartsTo(e, safe.show.drones[0].path, 120.0),
            ExportParams{}.max_fit_error_m);
}

TEST(ExportPartsTest, PartsDecodeOnlyWithIncreasingStartTimesAndNameTheFaultyPart) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 1, .duration_s = 12.0});
  RecordingVerifier verifier;
  const std::array<ExportFormat, 1> formats = {ExportFormat::kCrazyflie};
  auto result = ExportShow(safe, formats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(result && result->AllPassed());
  const std::string bytes = FilesOf(*result).at("crazyflie/drone_0000/trajectory.bin");
  const std::array<CrazyfliePartBytes, 2> backwards = {
      CrazyfliePartBytes{Bytes(bytes), false, 5.0}, CrazyfliePartBytes{Bytes(bytes), false, 5.0}};
  auto same_start = DecodeCrazyflieParts(backwards, 30.0);
  ASSERT_FALSE(same_start);
  EXPECT_EQ(same_start.error().code, ErrorCode::kCorruptData);
  const std::string cut = bytes.substr(0, bytes.size() - 1);
  const std::array<CrazyfliePartBytes, 2> truncated = {CrazyfliePartBytes{Bytes(bytes), false, 0.0},
                                                       CrazyfliePartBytes{Bytes(cut), false, 20.0}};
  auto bad = DecodeCrazyflieParts(truncated, 30.0);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("trajectory part 1"), std::string::npos)
      << bad.error().message;
  // Two good parts: the second replaces the first from its start time on.
  const std::array<CrazyfliePartBytes, 2> twice = {CrazyfliePartBytes{Bytes(bytes), false, 0.0},
                                                   CrazyfliePartBytes{Bytes(bytes), false, 2.0}};
  auto both = DecodeCrazyflieParts(twice, 30.0);
  auto one = DecodeCrazyflieTrajectory(Bytes(bytes), false, 0.0, 30.0);
  ASSERT_TRUE(both && one);
  EXPECT_LE((both->Evaluate(1.0) - one->Evaluate(1.0)).norm(), kFloatNoiseM);
  EXPECT_LE((both->Evaluate(2.5) - one->Evaluate(0.5)).norm(), kFloatNoiseM);
}

// One drone whose colours flicker every frame: its light programme is longer than the
// Crazyflie's 4092-byte light memory, but within the .skyc player's 65535 bytes.
SafeShow FlickeringShow() {
  return testing::MakeTestSafeShow({.drones = 2, .duration_s = 60.0, .flickering_drones = {1}});
}

TEST(ExportStatusTest, AFormatThatFailsIsReportedAndTheOthersAreStillWritten) {
  const SafeShow safe = FlickeringShow();
  RecordingVerifier verifier;
  auto result = ExportShow(safe, kAllExportFormats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_EQ(result->formats.size(), 4u);
  EXPECT_FALSE(result->AllPassed());
  EXPECT_TRUE(result->AnyPassed());
  const auto files = FilesOf(*result);
  for (const FormatSummary& f : result->formats) {
    const std::string name(ExportFormatName(f.format));
    const bool has_files = std::any_of(files.begin(), files.end(), [&](const auto& kv) {
      return kv.first.rfind(name + "/", 0) == 0;
    });
    if (f.format == ExportFormat::kCrazyflie) {
      EXPECT_FALSE(f.passed);
      EXPECT_FALSE(has_files);
      EXPECT_NE(f.failure.find("drone_0001"), std::string::npos) << f.failure;
      EXPECT_NE(f.failure.find("led_tolerance_levels"), std::string::npos) << f.failure;
      ASSERT_EQ(f.failed_drones.size(), 1u);
      EXPECT_EQ(f.failed_drones[0].drone, 1);
    } else {
      EXPECT_TRUE(f.passed) << name << ": " << f.failure;
      EXPECT_TRUE(has_files) << name;
      EXPECT_TRUE(files.count(name + "/safety_certificate.json")) << name;
    }
  }
  const auto failure = result->Failure();
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->code, ErrorCode::kInfeasible);
  EXPECT_EQ(failure->message.rfind("1 of 4 export format(s) failed", 0), 0u) << failure->message;
  EXPECT_NE(failure->message.find("written and verified: crazyswarm2, skyc, csv"),
            std::string::npos)
      << failure->message;
  int errors = 0;
  for (const Diagnostic& d : result->diagnostics) {
    if (d.severity != Severity::kError) continue;
    ++errors;
    EXPECT_EQ(d.code, "export.format-failed");
    EXPECT_EQ(d.drone, 1);
  }
  EXPECT_EQ(errors, 1);
  const nlohmann::json summary = result->Summary();
  EXPECT_EQ(summary["version"], 2);
  EXPECT_FALSE(summary["passed"].get<bool>());
  EXPECT_EQ(summary["failed_formats"], nlohmann::json::array({"crazyflie"}));
  EXPECT_EQ(summary["formats"][0]["status"], "failed");
  EXPECT_FALSE(summary["formats"][0]["certificate_passed"].get<bool>());
  EXPECT_EQ(summary["formats"][0]["failed_drones"][0]["drone"], 1);
  EXPECT_EQ(summary["formats"][3]["status"], "passed");
}

TEST(ExportStatusTest, WritingAPartialExportRemovesTheFailedFormatsOldFiles) {
  const SafeShow safe = FlickeringShow();
  RecordingVerifier verifier;
  auto result = ExportShow(safe, kAllExportFormats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(result) << result.error().message;
  swan::testing::TempDir dir;
  const auto stale = dir.Path() / "crazyflie" / "drone_0000" / "trajectory.bin";
  std::filesystem::create_directories(stale.parent_path());
  { std::ofstream(stale) << "from an earlier export"; }
  ASSERT_TRUE(WriteExport(*result, dir.Path()));
  EXPECT_FALSE(std::filesystem::exists(dir.Path() / "crazyflie"));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "skyc" / "show.skyc"));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "csv" / "drone_0001.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "crazyswarm2" / "crazyflies.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir.Path() / "export.json"));
}

TEST(ExportStatusTest, WhenEveryFormatFailsNothingIsReturnedToWrite) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 3});
  RecordingVerifier verifier;
  verifier.pass = false;
  auto result = ExportShow(safe, kAllExportFormats, ExportParams{}, verifier.Make());
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_FALSE(result->AnyPassed());
  EXPECT_TRUE(result->files.empty());
  EXPECT_NE(result->Failure()->message.find("nothing was written"), std::string::npos);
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
  ASSERT_TRUE(a->AllPassed() && b->AllPassed());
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
