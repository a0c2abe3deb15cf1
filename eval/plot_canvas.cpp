#include "pidloc/eval/plot_canvas.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace pidloc::eval {
namespace {
constexpr int kMarginLeft = 100;
constexpr int kMarginRight = 30;
constexpr int kMarginTop = 50;
constexpr int kMarginBottom = 75;
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

struct Range {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  void include(double v) {
    low = std::min(low, v);
    high = std::max(high, v);
  }
  double span() const { return high - low; }
};

// A flat range (a straight line seen edge-on, an error that is constant) still needs an extent.
Range padded(Range r) {
  const double pad = r.span() > 0.0 ? 0.05 * r.span() : std::max(1.0, std::abs(r.low) * 0.1);
  return {r.low - pad, r.high + pad};
}

double niceStep(double span, int target_count) {
  const double raw = span / std::max(1, target_count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double factor : {1.0, 2.0, 5.0, 10.0}) {
    if (factor * magnitude >= raw) return factor * magnitude;
  }
  return 10.0 * magnitude;
}

std::string tickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(value) < step * 1e-6) value = 0.0;  // no "-0.0"
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

void putCentred(cv::Mat& image, const std::string& text, cv::Point centre, double scale,
                int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  cv::putText(image, text, {centre.x - size.width / 2, centre.y + size.height / 2}, kFont, scale,
              kBlack, thickness, cv::LINE_AA);
}

// OpenCV writes only horizontally: draw the y-axis title on its own strip and turn it.
void putVertical(cv::Mat& image, const std::string& text, cv::Point centre, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, image.type(), kWhite);
  cv::putText(strip, text, {2, size.height + 2}, kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols,
                        turned.rows);
  const cv::Rect clipped = target & cv::Rect(0, 0, image.cols, image.rows);
  turned(cv::Rect(clipped.x - target.x, clipped.y - target.y, clipped.width, clipped.height))
      .copyTo(image(clipped));
}
}  // namespace

std::vector<double> niceTicks(double low, double high, int target_count) {
  if (!(high > low)) return {low};
  const double step = niceStep(high - low, target_count);
  std::vector<double> ticks;
  for (double t = std::ceil(low / step) * step; t <= high + 1e-9 * step; t += step) {
    ticks.push_back(t);
  }
  return ticks;
}

cv::Scalar seriesColor(std::size_t index) {
  static const std::vector<cv::Scalar> palette = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return palette[index % palette.size()];
}

cv::Mat renderLinePlot(const PlotSpec& spec) {
  const int plot_width = spec.width - kMarginLeft - kMarginRight;
  const int plot_height = spec.height - kMarginTop - kMarginBottom;
  if (plot_width < 50 || plot_height < 50) {
    throw std::invalid_argument("plot too small for its axes: " + std::to_string(spec.width) + "x" +
                                std::to_string(spec.height) + " px");
  }
  Range x_range, y_range;
  for (const PlotSeries& s : spec.series) {
    for (const Eigen::Vector2d& p : s.points) {
      x_range.include(p.x());
      y_range.include(p.y());
    }
  }
  if (!(x_range.span() >= 0.0)) throw std::invalid_argument("nothing to plot: no points");
  if (spec.y_from_zero) y_range.include(0.0);
  x_range = padded(x_range);
  y_range = padded(y_range);

  double x_per_px = x_range.span() / plot_width;
  double y_per_px = y_range.span() / plot_height;
  if (spec.equal_aspect) {
    // Widen the tighter axis about its centre until both have the same metres per pixel.
    const double per_px = std::max(x_per_px, y_per_px);
    const double x_mid = 0.5 * (x_range.low + x_range.high);
    const double y_mid = 0.5 * (y_range.low + y_range.high);
    x_range = {x_mid - 0.5 * per_px * plot_width, x_mid + 0.5 * per_px * plot_width};
    y_range = {y_mid - 0.5 * per_px * plot_height, y_mid + 0.5 * per_px * plot_height};
    x_per_px = y_per_px = per_px;
  }
  auto to_pixel = [&](const Eigen::Vector2d& p) {
    return cv::Point(
        kMarginLeft + static_cast<int>(std::lround((p.x() - x_range.low) / x_per_px)),
        kMarginTop + plot_height - static_cast<int>(std::lround((p.y() - y_range.low) / y_per_px)));
  };

  cv::Mat image(spec.height, spec.width, CV_8UC3, kWhite);
  const cv::Rect frame(kMarginLeft, kMarginTop, plot_width, plot_height);

  // Grid lines and tick labels first, so that the data draws over them.
  const std::vector<double> x_ticks = niceTicks(x_range.low, x_range.high, 8);
  const std::vector<double> y_ticks = niceTicks(y_range.low, y_range.high, 6);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1.0;
  for (double t : x_ticks) {
    const int u = to_pixel({t, y_range.low}).x;
    cv::line(image, {u, frame.y}, {u, frame.br().y}, kGrid, 1);
    cv::line(image, {u, frame.br().y}, {u, frame.br().y + 6}, kBlack, 1);
    putCentred(image, tickLabel(t, x_step), {u, frame.br().y + 20}, 0.45, 1);
  }
  for (double t : y_ticks) {
    const int v = to_pixel({x_range.low, t}).y;
    cv::line(image, {frame.x, v}, {frame.br().x, v}, kGrid, 1);
    cv::line(image, {frame.x - 6, v}, {frame.x, v}, kBlack, 1);
    const std::string label = tickLabel(t, y_step);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(label, kFont, 0.45, 1, &baseline);
    cv::putText(image, label, {frame.x - 10 - size.width, v + size.height / 2}, kFont, 0.45, kBlack,
                1, cv::LINE_AA);
  }

  for (const PlotSeries& s : spec.series) {
    std::vector<cv::Point> pixels;
    pixels.reserve(s.points.size());
    for (const Eigen::Vector2d& p : s.points) pixels.push_back(to_pixel(p));
    if (pixels.size() == 1) {
      cv::circle(image, pixels.front(), s.thickness + 1, s.color, cv::FILLED, cv::LINE_AA);
    } else {
      cv::polylines(image, pixels, false, s.color, s.thickness, cv::LINE_AA);
    }
  }
  cv::rectangle(image, frame, kBlack, 1);

  putCentred(image, spec.title, {spec.width / 2, kMarginTop / 2}, 0.7, 2);
  putCentred(image, spec.x_label, {frame.x + plot_width / 2, spec.height - 25}, 0.55, 1);
  putVertical(image, spec.y_label, {22, frame.y + plot_height / 2}, 0.55);

  // Legend: top-right inside the frame, on a white box so that the data cannot hide it.
  std::vector<const PlotSeries*> listed;
  for (const PlotSeries& s : spec.series) {
    if (!s.label.empty()) listed.push_back(&s);
  }
  if (!listed.empty()) {
    int text_width = 0;
    for (const PlotSeries* s : listed) {
      int baseline = 0;
      text_width = std::max(text_width, cv::getTextSize(s->label, kFont, 0.5, 1, &baseline).width);
    }
    const int row = 22;
    const cv::Rect box(frame.br().x - text_width - 60, frame.y + 10, text_width + 50,
                       row * static_cast<int>(listed.size()) + 8);
    cv::rectangle(image, box, kWhite, cv::FILLED);
    cv::rectangle(image, box, kBlack, 1);
    for (std::size_t i = 0; i < listed.size(); ++i) {
      const int v = box.y + 4 + row * static_cast<int>(i) + row / 2;
      cv::line(image, {box.x + 8, v}, {box.x + 32, v}, listed[i]->color, 3, cv::LINE_AA);
      cv::putText(image, listed[i]->label, {box.x + 40, v + 5}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
    }
  }
  return image;
}

}  // namespace pidloc::eval
