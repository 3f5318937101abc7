#include "core/report/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/report/report.h"

namespace swan::report {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// About five round tick values covering [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::string Text(double x, double y, const std::string& text, const std::string& anchor,
                 const std::string& extra = "") {
  return "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" text-anchor=\"" + anchor + "\"" + extra +
         ">" + HtmlEscape(text) + "</text>";
}

std::string SvgOpen(int width, int height) {
  return "<svg width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) +
         "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) +
         "\" font-family=\"sans-serif\" font-size=\"12\" role=\"img\">";
}

}  // namespace

std::string FormatNumber(double value, int significant) {
  if (!std::isfinite(value)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*g", significant, value);
  return buf;
}

std::string LineChart(const std::vector<ChartSeries>& series, const LineChartOptions& o) {
  constexpr double kLeft = 64.0, kRight = 150.0, kTop = 28.0, kBottom = 44.0;
  const double w = o.width_px, h = o.height_px;
  const double pw = w - kLeft - kRight, ph = h - kTop - kBottom;
  const double xr = o.x_max > o.x_min ? o.x_max - o.x_min : 1.0;
  const double yr = o.y_max > o.y_min ? o.y_max - o.y_min : 1.0;
  auto sx = [&](double x) { return kLeft + (x - o.x_min) / xr * pw; };
  auto sy = [&](double y) {
    return kTop + ph - (std::clamp(y, o.y_min, o.y_max) - o.y_min) / yr * ph;
  };
  std::string s = SvgOpen(o.width_px, o.height_px);
  s += "<rect x=\"0\" y=\"0\" width=\"" + Num(w) + "\" height=\"" + Num(h) + "\" fill=\"#fff\"/>";
  s += Text(kLeft, 16, o.title, "start", " font-weight=\"bold\"");
  for (double t : Ticks(o.x_min, o.x_max)) {
    s += "<line x1=\"" + Num(sx(t)) + "\" y1=\"" + Num(kTop) + "\" x2=\"" + Num(sx(t)) +
         "\" y2=\"" + Num(kTop + ph) + "\" stroke=\"#e5e5e5\"/>";
    s += Text(sx(t), kTop + ph + 16, FormatNumber(t), "middle");
  }
  for (double t : Ticks(o.y_min, o.y_max)) {
    s += "<line x1=\"" + Num(kLeft) + "\" y1=\"" + Num(sy(t)) + "\" x2=\"" + Num(kLeft + pw) +
         "\" y2=\"" + Num(sy(t)) + "\" stroke=\"#e5e5e5\"/>";
    s += Text(kLeft - 6, sy(t) + 4, FormatNumber(t), "end");
  }
  s += "<rect x=\"" + Num(kLeft) + "\" y=\"" + Num(kTop) + "\" width=\"" + Num(pw) +
       "\" height=\"" + Num(ph) + "\" fill=\"none\" stroke=\"#444\"/>";
  s += Text(kLeft + pw / 2, h - 8, o.x_label, "middle");
  s += Text(14, kTop + ph / 2, o.y_label, "middle",
            " transform=\"rotate(-90 14 " + Num(kTop + ph / 2) + ")\"");
  if (o.reference_y) {
    const double y = sy(*o.reference_y);
    s += "<line x1=\"" + Num(kLeft) + "\" y1=\"" + Num(y) + "\" x2=\"" + Num(kLeft + pw) +
         "\" y2=\"" + Num(y) + "\" stroke=\"#d62728\" stroke-width=\"1.5\"/>";
    s += Text(kLeft + pw + 6, y + 4, o.reference_label, "start", " fill=\"#d62728\"");
  }
  double legend_y = kTop + 40;
  for (const ChartSeries& c : series) {
    std::string path;
    bool pen_down = false;
    for (const auto& [x, y] : c.points) {
      if (!std::isfinite(y) || !std::isfinite(x)) {
        pen_down = false;
        continue;
      }
      path += (pen_down ? "L" : "M") + Num(sx(x)) + " " + Num(sy(y)) + " ";
      pen_down = true;
    }
    if (!path.empty()) {
      s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + c.colour +
           "\" stroke-width=\"1.5\"" + (c.dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>";
    }
    s += "<line x1=\"" + Num(kLeft + pw + 6) + "\" y1=\"" + Num(legend_y) + "\" x2=\"" +
         Num(kLeft + pw + 26) + "\" y2=\"" + Num(legend_y) + "\" stroke=\"" + c.colour +
         "\" stroke-width=\"2\"" + (c.dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>";
    s += Text(kLeft + pw + 30, legend_y + 4, c.name, "start");
    legend_y += 18;
  }
  s += "</svg>";
  return s;
}

std::string BarChart(const std::vector<Bar>& bars, const std::string& title,
                     const std::string& unit_label, int width_px) {
  constexpr double kLeft = 110.0, kRight = 110.0, kTop = 28.0, kRow = 24.0, kBottom = 36.0;
  const double height =
      kTop + kRow * static_cast<double>(std::max<std::size_t>(bars.size(), 1)) + kBottom;
  const double pw = width_px - kLeft - kRight;
  double max_value = 0.0;
  for (const Bar& b : bars) max_value = std::max(max_value, b.value);
  if (!(max_value > 0.0)) max_value = 1.0;
  std::string s = SvgOpen(width_px, static_cast<int>(height));
  s += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(width_px) + "\" height=\"" + Num(height) +
       "\" fill=\"#fff\"/>";
  s += Text(kLeft, 16, title, "start", " font-weight=\"bold\"");
  const double axis_y = kTop + kRow * static_cast<double>(bars.size());
  for (double t : Ticks(0.0, max_value)) {
    const double x = kLeft + t / max_value * pw;
    s += "<line x1=\"" + Num(x) + "\" y1=\"" + Num(kTop) + "\" x2=\"" + Num(x) + "\" y2=\"" +
         Num(axis_y) + "\" stroke=\"#e5e5e5\"/>";
    s += Text(x, axis_y + 14, FormatNumber(t), "middle");
  }
  s += Text(kLeft + pw / 2, axis_y + 30, unit_label, "middle");
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double y = kTop + kRow * static_cast<double>(i);
    const double bw = std::max(0.0, bars[i].value) / max_value * pw;
    s += Text(kLeft - 6, y + 16, bars[i].label, "end");
    s += "<rect x=\"" + Num(kLeft) + "\" y=\"" + Num(y + 4) + "\" width=\"" + Num(bw) +
         "\" height=\"" + Num(kRow - 8) + "\" fill=\"#4c78a8\"/>";
    s += Text(kLeft + bw + 6, y + 16, bars[i].value_text, "start");
  }
  s += "</svg>";
  return s;
}

std::string Scatter(const std::vector<ScatterPoint>& points, const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi, const std::string& caption, int size_px) {
  const double size = size_px;
  constexpr double kMargin = 12.0, kCaption = 20.0;
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-6);
  const double scale = (size - 2 * kMargin) / std::max(extent.x(), extent.y());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  std::string s = SvgOpen(size_px, size_px + static_cast<int>(kCaption));
  s += "<rect x=\"0\" y=\"0\" width=\"" + Num(size) + "\" height=\"" + Num(size) +
       "\" fill=\"#0b0d12\"/>";
  for (const ScatterPoint& p : points) {
    const double x = size / 2 + (p.xy.x() - centre.x()) * scale;
    const double y = size / 2 - (p.xy.y() - centre.y()) * scale;
    char colour[16];
    if (p.lit) {
      std::snprintf(colour, sizeof(colour), "#%02x%02x%02x", p.rgb[0], p.rgb[1], p.rgb[2]);
    } else {
      std::snprintf(colour, sizeof(colour), "#3a3f4a");
    }
    s += "<circle cx=\"" + Num(x) + "\" cy=\"" + Num(y) + "\" r=\"" + (p.lit ? "3" : "2") +
         "\" fill=\"" + colour + "\"/>";
  }
  s += Text(size / 2, size + 15, caption, "middle");
  s += "</svg>";
  return s;
}

}  // namespace swan::report
