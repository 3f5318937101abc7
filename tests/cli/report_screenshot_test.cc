// Renders report.html of a small generated project in headless Chromium and checks the picture:
// the page is not blank and every chart is drawn (issue 9: "open report.html in headless
// Chromium, take a screenshot, and check it renders: no broken charts").
//
// Its own main(): exits 77 (CTest's skip, tests/cli/CMakeLists.txt) when no Chromium is found.
// SWAN_CHROMIUM names the browser; otherwise chromium, chromium-browser or google-chrome on PATH.
// The screenshot and the page are kept in the working directory (the build tree) as
// report_screenshot.png and report_screenshot.html, to look at when a check fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kSkipExitCode = 77;
// The browser window: wide enough for the 720 px charts, tall enough for every chart (they all
// come before the certificate and tracker tables).
constexpr int kWindowWidthPx = 1100;
constexpr int kWindowHeightPx = 6000;
// Filled areas (bars, panels): a pixel has the fill's colour when no channel differs by more
// than this (the page's #222 text is 23 away from the panels' #0b0d12).
constexpr int kColourTolerance = 12;
// Lines are antialiased: a pixel is ink of colour c with coverage a over the white page when
// 255 - pixel = a (255 - c) per channel within this residual, and a >= kMinLineCoverage.
constexpr double kLineResidual = 12.0;
constexpr double kMinLineCoverage = 0.5;
// A page is not blank when at least this share of its pixels is visibly not white: darker than
// white by this much, summed over the channels.
constexpr double kMinInkShare = 0.03;
constexpr int kInkDarkness = 90;
// Figure 3's flown line (#1f77b4, 1.5 px): at least this many pixels in at least this many
// columns (its legend swatch has 20).
constexpr int kMinLinePixels = 150;
constexpr int kMinLineColumns = 100;
// Figure 3's allowed-minimum line (#d62728) spans the plot (506 px at the default size).
constexpr int kMinReferenceLineRunPx = 400;
// Figure 6's bars (#4c78a8, 16 px tall): the longest is the plot's full width (500 px).
constexpr int kMinBarPixels = 16 * 300;
// Formation snapshots: dark 300 x 300 panels (#0b0d12), all of them on the page.
constexpr double kMinPanelShare = 0.8;
constexpr int kPanelSidePx = 300;
constexpr int kPanelPx = kPanelSidePx * kPanelSidePx;

std::string& ChromiumPath() {
  static std::string path;
  return path;
}

std::string FindChromium() {
  if (const char* env = std::getenv("SWAN_CHROMIUM"); env != nullptr && *env != '\0') {
    return fs::exists(env) ? env : "";
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
      const fs::path candidate = fs::path(dir) / name;
      if (fs::exists(candidate)) return candidate.string();
    }
  }
  return "";
}

struct Rgb {
  int r, g, b;
};

bool IsFill(const cv::Vec3b& bgr, Rgb c) {
  return std::abs(bgr[2] - c.r) <= kColourTolerance && std::abs(bgr[1] - c.g) <= kColourTolerance &&
         std::abs(bgr[0] - c.b) <= kColourTolerance;
}

bool IsLine(const cv::Vec3b& bgr, Rgb c) {
  const double ink[3] = {255.0 - bgr[2], 255.0 - bgr[1], 255.0 - bgr[0]};
  const double full[3] = {255.0 - c.r, 255.0 - c.g, 255.0 - c.b};
  double dot = 0.0, norm = 0.0;
  for (int k = 0; k < 3; ++k) {
    dot += ink[k] * full[k];
    norm += full[k] * full[k];
  }
  const double coverage = dot / norm;
  if (coverage < kMinLineCoverage) return false;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ink[k] - coverage * full[k]) > kLineResidual) return false;
  }
  return true;
}

constexpr Rgb kPanel = {0x0b, 0x0d, 0x12};

struct ColourStats {
  int pixels = 0;
  int columns = 0;          // columns with at least one such pixel
  int longest_row_run = 0;  // most such pixels in one row
};

// Over the rows from first_row down.
template <typename Match>
ColourStats Measure(const cv::Mat& image, Rgb colour, Match match, int first_row = 0) {
  ColourStats s;
  std::vector<bool> column(static_cast<std::size_t>(image.cols), false);
  for (int y = std::max(first_row, 0); y < image.rows; ++y) {
    int row = 0;
    for (int x = 0; x < image.cols; ++x) {
      if (!match(image.at<cv::Vec3b>(y, x), colour)) continue;
      ++s.pixels;
      ++row;
      column[static_cast<std::size_t>(x)] = true;
    }
    s.longest_row_run = std::max(s.longest_row_run, row);
  }
  s.columns = static_cast<int>(std::count(column.begin(), column.end(), true));
  return s;
}

// The <svg> elements of a page, in order.
std::vector<std::string> SvgElements(const std::string& html) {
  std::vector<std::string> out;
  for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at)) {
    const std::size_t end = html.find("</svg>", at);
    if (end == std::string::npos) break;
    out.push_back(html.substr(at, end + 6 - at));
    at = end;
  }
  return out;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// Every geometric attribute of every element is a list of finite numbers: a NaN or an infinity
// in a coordinate is what a broken chart looks like in its source.
std::vector<std::string> BadGeometry(const std::string& svg) {
  static const std::regex kAttribute(
      R"re(\s(x|y|x1|y1|x2|y2|cx|cy|r|width|height|d|viewBox)="([^"]*)")re");
  std::vector<std::string> bad;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kAttribute);
       it != std::sregex_iterator(); ++it) {
    std::string value = (*it)[2].str();
    std::replace_if(
        value.begin(), value.end(), [](char c) { return c == 'M' || c == 'L' || c == ','; }, ' ');
    std::stringstream tokens(value);
    std::string token;
    int numbers = 0;
    while (tokens >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
        bad.push_back((*it)[0].str());
        break;
      }
      ++numbers;
    }
    if (numbers == 0) bad.push_back((*it)[0].str());
  }
  return bad;
}

class ReportScreenshotTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    // The small project of the CLI tests (cli_test.cc): the embedded default prompt, a 12-frame
    // studio clip and 30 drones, every stage up to the report with its default backend.
    const auto run = testing::Swan(*dir_,
                                   "--json run --video.frames=12 --video.width-px=320 "
                                   "--video.height-px=180 --project.drones=30 --until report");
    ASSERT_EQ(run.status, 0) << run.err;
    const auto j = nlohmann::json::parse(run.out);
    for (const auto& stage : j["stages"]) {
      if (stage["stage"] == "report") report_dir_ = *dir_ / stage["dir"].get<std::string>();
    }
    ASSERT_FALSE(report_dir_.empty()) << run.out;
    html_ = ReadFileToString(report_dir_ / "report.html").value_or("");
    metrics_ = nlohmann::json::parse(ReadFileToString(report_dir_ / "metrics.json").value_or(""),
                                     nullptr, false);
    fs::copy_file(report_dir_ / "report.html", "report_screenshot.html",
                  fs::copy_options::overwrite_existing);

    const fs::path png = fs::absolute("report_screenshot.png");
    fs::remove(png);
    const std::string command =
        "timeout 120 '" + ChromiumPath() +
        "' --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
        "--no-default-browser-check --disable-extensions --disable-dev-shm-usage "
        "--force-device-scale-factor=1 "
        "--user-data-dir='" +
        (*dir_ / "chromium-profile").string() +
        "' --window-size=" + std::to_string(kWindowWidthPx) + "," +
        std::to_string(kWindowHeightPx) + " --screenshot='" + png.string() + "' 'file://" +
        fs::absolute(report_dir_ / "report.html").string() + "' >'" +
        (*dir_ / "chromium.log").string() + "' 2>&1";
    const int status = std::system(command.c_str());
    chromium_log_ = ReadFileToString(*dir_ / "chromium.log").value_or("");
    ASSERT_EQ(status, 0) << command << "\n" << chromium_log_;
    screenshot_ = cv::imread(png.string(), cv::IMREAD_COLOR);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static testing::TempDir* dir_;
  static fs::path report_dir_;
  static std::string html_;
  static nlohmann::json metrics_;
  static std::string chromium_log_;
  static cv::Mat screenshot_;
};

testing::TempDir* ReportScreenshotTest::dir_ = nullptr;
fs::path ReportScreenshotTest::report_dir_;
std::string ReportScreenshotTest::html_;
nlohmann::json ReportScreenshotTest::metrics_;
std::string ReportScreenshotTest::chromium_log_;
cv::Mat ReportScreenshotTest::screenshot_;

TEST_F(ReportScreenshotTest, EverySvgChartHasFiniteGeometryAndSomethingToDraw) {
  ASSERT_FALSE(html_.empty());
  const std::vector<std::string> svgs = SvgElements(html_);
  int line_charts = 0, bar_charts = 0, snapshots = 0;
  for (const std::string& svg : svgs) {
    EXPECT_EQ(BadGeometry(svg), std::vector<std::string>{}) << svg.substr(0, 200);
    if (svg.find("(Figure 3)") != std::string::npos) {
      ++line_charts;
      // Two series (flown, reference), each a path of many vertices.
      static const std::regex kPath(R"re(<path d="([^"]*)")re");
      int paths = 0;
      for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kPath);
           it != std::sregex_iterator(); ++it) {
        EXPECT_GE(Count((*it)[1].str(), "L"), 10) << "a Figure 3 curve with too few points";
        ++paths;
      }
      EXPECT_EQ(paths, 2);
    } else if (svg.find("(Figure 6)") != std::string::npos) {
      ++bar_charts;
      EXPECT_EQ(Count(svg, "fill=\"#4c78a8\""),
                static_cast<int>(metrics_["figure6"]["stages"].size()));
    } else if (svg.find("fill=\"#0b0d12\"") != std::string::npos) {
      ++snapshots;
      EXPECT_GE(Count(svg, "<circle"), 1) << "a formation snapshot without drones";
    } else {
      ADD_FAILURE() << "an svg the test does not know: " << svg.substr(0, 200);
    }
  }
  EXPECT_EQ(line_charts, 1);
  EXPECT_EQ(bar_charts, 1);
  EXPECT_EQ(snapshots, 3);
}

TEST_F(ReportScreenshotTest, ChromiumDrawsAPageThatIsNotBlank) {
  ASSERT_FALSE(screenshot_.empty()) << chromium_log_;
  EXPECT_EQ(screenshot_.cols, kWindowWidthPx);
  EXPECT_EQ(screenshot_.rows, kWindowHeightPx);
  int ink = 0;
  for (int y = 0; y < screenshot_.rows; ++y) {
    for (int x = 0; x < screenshot_.cols; ++x) {
      const cv::Vec3b p = screenshot_.at<cv::Vec3b>(y, x);
      if (3 * 255 - p[0] - p[1] - p[2] > kInkDarkness) ++ink;
    }
  }
  EXPECT_GT(static_cast<double>(ink) / screenshot_.total(), kMinInkShare);
}

// The last row of the formation snapshots' dark panels: the preview stills (the snapshots and the
// reference video's first frame, whose sky and sea would pass for chart ink) end there, and every
// chart comes after them (report.cc).
int StillsBottomRow(const cv::Mat& image) {
  for (int y = image.rows - 1; y >= 0; --y) {
    int dark = 0;
    for (int x = 0; x < image.cols; ++x) dark += IsFill(image.at<cv::Vec3b>(y, x), kPanel) ? 1 : 0;
    if (dark >= kPanelSidePx / 2) return y;
  }
  return -1;
}

TEST_F(ReportScreenshotTest, ChromiumDrawsEveryChart) {
  ASSERT_FALSE(screenshot_.empty()) << chromium_log_;
  const ColourStats panels = Measure(screenshot_, kPanel, IsFill);
  EXPECT_GE(panels.pixels, static_cast<int>(3 * kMinPanelShare * kPanelPx))
      << "the three formation snapshots";
  const int charts_top = StillsBottomRow(screenshot_) + 1;
  const ColourStats flown = Measure(screenshot_, {0x1f, 0x77, 0xb4}, IsLine, charts_top);
  EXPECT_GE(flown.pixels, kMinLinePixels) << "Figure 3's flown curve";
  EXPECT_GE(flown.columns, kMinLineColumns) << "Figure 3's flown curve";
  const ColourStats allowed = Measure(screenshot_, {0xd6, 0x27, 0x28}, IsLine, charts_top);
  EXPECT_GE(allowed.longest_row_run, kMinReferenceLineRunPx) << "Figure 3's allowed minimum";
  const ColourStats bars = Measure(screenshot_, {0x4c, 0x78, 0xa8}, IsFill, charts_top);
  EXPECT_GE(bars.pixels, kMinBarPixels) << "Figure 6's bars";
  std::printf(
      "snapshot panels: %d px; charts from row %d: flown line %d px in %d columns, "
      "allowed-minimum line %d px in one row, bars %d px\n",
      panels.pixels, charts_top, flown.pixels, flown.columns, allowed.longest_row_run, bars.pixels);
}

}  // namespace
}  // namespace swan

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  swan::ChromiumPath() = swan::FindChromium();
  if (swan::ChromiumPath().empty()) {
    std::fprintf(stderr, "skipping the report screenshot test: no chromium (set SWAN_CHROMIUM)\n");
    return swan::kSkipExitCode;
  }
  return RUN_ALL_TESTS();
}
