#include "core/segment/color_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/core.hpp>

namespace swan::segment {
namespace {

// Binomial weights of the smoothing kernel (σ = 1 cell): a colour spreads to its neighbouring
// cells, so a surface whose shade drifts by a cell is still recognised.
constexpr float kKernel[5] = {1.0F / 16, 4.0F / 16, 6.0F / 16, 4.0F / 16, 1.0F / 16};

// One axis of the separable blur over a (nx, ny, nz) table, axis 0, 1 or 2, zero outside. Every
// cell sums its taps in the same order (k = -2 .. 2, the taps outside the table left out), however
// the table is walked: along the last axis line by line, along the others a whole slice of the
// later axes at a time (contiguous, so the sums vectorise).
void BlurAxis(std::vector<float>& table, int nx, int ny, int nz, int axis) {
  const int n[3] = {nx, ny, nz};
  const int length = n[axis];
  int inner = 1;
  for (int a = axis + 1; a < 3; ++a) inner *= n[a];
  const auto block_size = static_cast<std::size_t>(length) * static_cast<std::size_t>(inner);
  const std::size_t blocks = table.size() / block_size;
  std::vector<float> in(block_size);
  for (std::size_t b = 0; b < blocks; ++b) {
    float* block = table.data() + b * block_size;
    std::copy(block, block + block_size, in.begin());
    for (int p = 0; p < length; ++p) {
      float* out = block + static_cast<std::size_t>(p) * inner;
      if (inner == 1) {
        float sum = 0.0F;
        for (int k = -2; k <= 2; ++k) {
          const int q = p + k;
          if (q >= 0 && q < length) sum += kKernel[k + 2] * in[static_cast<std::size_t>(q)];
        }
        *out = sum;
        continue;
      }
      std::fill(out, out + inner, 0.0F);
      for (int k = -2; k <= 2; ++k) {
        const int q = p + k;
        if (q < 0 || q >= length) continue;
        const float w = kKernel[k + 2];
        const float* src = in.data() + static_cast<std::size_t>(q) * inner;
        for (int i = 0; i < inner; ++i) out[i] += w * src[i];
      }
    }
  }
}

}  // namespace

ColorHistogram::ColorHistogram(int luma_bins, int chroma_bins, int row_bands)
    : luma_bins_(std::clamp(luma_bins, 2, 64)),
      chroma_bins_(std::clamp(chroma_bins, 2, 64)),
      row_bands_(std::clamp(row_bands, 1, 32)),
      cells_(luma_bins_ * chroma_bins_ * chroma_bins_),
      counts_(static_cast<std::size_t>(row_bands_ * cells_), 0.0),
      band_total_(static_cast<std::size_t>(row_bands_), 0.0),
      density_(counts_.size(), 0.0F) {}

int ColorHistogram::Index(const cv::Vec3b& ycc) const {
  const int y = ycc[0] * luma_bins_ / 256;
  const int cr = ycc[1] * chroma_bins_ / 256;
  const int cb = ycc[2] * chroma_bins_ / 256;
  return (y * chroma_bins_ + cr) * chroma_bins_ + cb;
}

void ColorHistogram::Bands(float row_fraction, int& b0, int& b1, float& w1) const {
  if (row_bands_ == 1) {
    b0 = b1 = 0;
    w1 = 0.0F;
    return;
  }
  const float b = std::clamp(row_fraction * static_cast<float>(row_bands_) - 0.5F, 0.0F,
                             static_cast<float>(row_bands_ - 1));
  b0 = std::min(static_cast<int>(b), row_bands_ - 1);
  b1 = std::min(b0 + 1, row_bands_ - 1);
  w1 = b - static_cast<float>(b0);
}

void ColorHistogram::Scale(double factor) {
  for (double& c : counts_) c *= factor;
  for (double& t : band_total_) t *= factor;
  total_ *= factor;
}

void ColorHistogram::AddPixels(const cv::Mat& ycc, const cv::Mat& mask, double total_weight) {
  assert(ycc.type() == CV_8UC3);
  assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == ycc.size()));
  const int selected = mask.empty() ? static_cast<int>(ycc.total()) : cv::countNonZero(mask);
  if (selected == 0 || total_weight <= 0.0) return;
  const double w = total_weight / selected;
  for (int r = 0; r < ycc.rows; ++r) {
    const auto* px = ycc.ptr<cv::Vec3b>(r);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(r);
    int b0 = 0;
    int b1 = 0;
    float w1 = 0.0F;
    Bands((static_cast<float>(r) + 0.5F) / static_cast<float>(ycc.rows), b0, b1, w1);
    const double wa = w * (1.0 - w1);
    const double wb = w * w1;
    double* ca = counts_.data() + static_cast<std::ptrdiff_t>(b0) * cells_;
    double* cb = counts_.data() + static_cast<std::ptrdiff_t>(b1) * cells_;
    int n = 0;
    for (int c = 0; c < ycc.cols; ++c) {
      if (m != nullptr && m[c] == 0) continue;
      const int i = Index(px[c]);
      ca[i] += wa;
      cb[i] += wb;
      ++n;
    }
    band_total_[static_cast<std::size_t>(b0)] += wa * n;
    band_total_[static_cast<std::size_t>(b1)] += wb * n;
  }
  total_ += total_weight;
}

void ColorHistogram::AddColor(const cv::Vec3b& ycc, double weight) {
  const int i = Index(ycc);
  for (int b = 0; b < row_bands_; ++b) {
    counts_[static_cast<std::size_t>(b * cells_ + i)] += weight;
    band_total_[static_cast<std::size_t>(b)] += weight;
  }
  total_ += weight;
}

void ColorHistogram::Update() {
  if (total_ <= 0.0) {
    std::fill(density_.begin(), density_.end(), 0.0F);
    return;
  }
  // Density relative to uniform: count / band total * number of cells.
  for (int b = 0; b < row_bands_; ++b) {
    const auto bi = static_cast<std::size_t>(b);
    std::vector<float> table(static_cast<std::size_t>(cells_), 0.0F);
    const double band_total = band_total_[bi];
    if (band_total > 1e-9 * total_) {
      const double norm = cells_ / band_total;
      for (int i = 0; i < cells_; ++i) {
        table[static_cast<std::size_t>(i)] =
            static_cast<float>(counts_[static_cast<std::size_t>(b * cells_ + i)] * norm);
      }
      BlurAxis(table, luma_bins_, chroma_bins_, chroma_bins_, 0);
      BlurAxis(table, luma_bins_, chroma_bins_, chroma_bins_, 1);
      BlurAxis(table, luma_bins_, chroma_bins_, chroma_bins_, 2);
    }
    std::copy(table.begin(), table.end(),
              density_.begin() + static_cast<std::ptrdiff_t>(b) * cells_);
  }
  // Bands without samples borrow the average of the bands that have some.
  std::vector<float> mean(static_cast<std::size_t>(cells_), 0.0F);
  int filled = 0;
  for (int b = 0; b < row_bands_; ++b) {
    if (band_total_[static_cast<std::size_t>(b)] <= 1e-9 * total_) continue;
    ++filled;
    for (int i = 0; i < cells_; ++i) {
      mean[static_cast<std::size_t>(i)] += density_[static_cast<std::size_t>(b * cells_ + i)];
    }
  }
  if (filled == 0 || filled == row_bands_) return;
  for (float& v : mean) v /= static_cast<float>(filled);
  for (int b = 0; b < row_bands_; ++b) {
    if (band_total_[static_cast<std::size_t>(b)] > 1e-9 * total_) continue;
    std::copy(mean.begin(), mean.end(), density_.begin() + static_cast<std::ptrdiff_t>(b) * cells_);
  }
}

float ColorHistogram::Density(const cv::Vec3b& ycc, float row_fraction) const {
  int b0 = 0;
  int b1 = 0;
  float w1 = 0.0F;
  Bands(row_fraction, b0, b1, w1);
  const int i = Index(ycc);
  return (1.0F - w1) * density_[static_cast<std::size_t>(b0 * cells_ + i)] +
         w1 * density_[static_cast<std::size_t>(b1 * cells_ + i)];
}

ColorModel::ColorModel(const ColorModelParams& params)
    : params_(params),
      background_(params.luma_bins, params.chroma_bins, params.row_bands),
      foreground_(params.luma_bins, params.chroma_bins, 1) {}

cv::Mat ColorModel::BorderMask(int width, int height) const {
  cv::Mat band(height, width, CV_8UC1, cv::Scalar(255));
  const int b =
      std::max(1, static_cast<int>(std::lround(params_.border_fraction * std::min(width, height))));
  if (width > 2 * b && height > 2 * b) {
    band(cv::Rect(b, b, width - 2 * b, height - 2 * b)).setTo(0);
  }
  return band;
}

void ColorModel::LearnBackground(const cv::Mat& ycc, const cv::Mat& exclude) {
  cv::Mat border = BorderMask(ycc.cols, ycc.rows);
  if (!exclude.empty()) border.setTo(0, exclude);
  background_.Scale(params_.memory);
  background_.AddPixels(ycc, border, 1.0);
  background_.Update();
}

void ColorModel::AddInteriorBackground(const cv::Mat& ycc, const cv::Mat& interior_background) {
  background_.AddPixels(ycc, interior_background, params_.interior_weight);
  background_.Update();
}

void ColorModel::LearnForeground(const cv::Mat& ycc, const cv::Mat& subject) {
  if (cv::countNonZero(subject) == 0) return;
  foreground_.Scale(params_.memory);
  foreground_.AddPixels(ycc, subject, 1.0);
  foreground_.Update();
}

void ColorModel::AddForegroundPrior(const std::vector<cv::Vec3b>& colors, double weight) {
  if (colors.empty() || weight <= 0.0) return;
  for (const auto& c : colors) {
    foreground_.AddColor(c, weight / static_cast<double>(colors.size()));
  }
  foreground_.Update();
}

float ColorModel::ForegroundProbability(const cv::Vec3b& ycc, float row_fraction) const {
  // Bayes' rule with equal priors: P(fg | c) = f(c) / (f(c) + b(c)), where f mixes the subject
  // density with a uniform one and b is the background density plus a floor.
  const float f =
      foreground_.Empty()
          ? 1.0F
          : static_cast<float>((1.0 - params_.foreground_uniform) * foreground_.Density(ycc) +
                               params_.foreground_uniform);
  const float b =
      background_.Density(ycc, row_fraction) + static_cast<float>(params_.background_epsilon);
  return f / (f + b);
}

cv::Mat ColorModel::ForegroundProbability(const cv::Mat& ycc, const cv::Mat& mask) const {
  assert(ycc.type() == CV_8UC3);
  cv::Mat out(ycc.size(), CV_32FC1, cv::Scalar(0.0F));
  for (int r = 0; r < ycc.rows; ++r) {
    const auto* px = ycc.ptr<cv::Vec3b>(r);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(r);
    auto* o = out.ptr<float>(r);
    const float row_fraction = (static_cast<float>(r) + 0.5F) / static_cast<float>(ycc.rows);
    for (int c = 0; c < ycc.cols; ++c) {
      if (m != nullptr && m[c] == 0) continue;
      o[c] = ForegroundProbability(px[c], row_fraction);
    }
  }
  return out;
}

}  // namespace swan::segment
