// Inline SVG charts for report.html: line charts (Figure 3), horizontal bar charts (Figure 6)
// and formation scatter plots (preview stills drawn from positions). Each function returns one
// complete <svg> element with explicit width, height and viewBox, using only elements and
// attributes every browser renders without scripts or external resources.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace swan::report {

struct ChartSeries {
  std::string name;
  std::string colour;  // CSS colour, e.g. "#1f77b4"
  bool dashed = false;
  // (x, y); a non-finite y breaks the line.
  std::vector<std::pair<double, double>> points;
};

struct LineChartOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  // A horizontal reference line (e.g. the allowed minimum) and its label.
  std::optional<double> reference_y;
  std::string reference_label;
  int width_px = 720;
  int height_px = 320;
};

std::string LineChart(const std::vector<ChartSeries>& series, const LineChartOptions& options);

struct Bar {
  std::string label;
  double value = 0.0;
  std::string value_text;  // printed at the end of the bar
};

std::string BarChart(const std::vector<Bar>& bars, const std::string& title,
                     const std::string& unit_label, int width_px = 720);

struct ScatterPoint {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  std::array<std::uint8_t, 3> rgb = {0, 0, 0};
  bool lit = false;  // unlit points are drawn dim grey
};

// A dark square panel with the points inside the box [lo, hi] (kept for all snapshots of one
// show, so they share a scale), y up.
std::string Scatter(const std::vector<ScatterPoint>& points, const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi, const std::string& caption, int size_px = 300);

// A compact number: 3 significant digits ("0.0123", "12.3", "1.23e+04"); "–" when not finite.
std::string FormatNumber(double value, int significant = 3);

}  // namespace swan::report
