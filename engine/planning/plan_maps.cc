#include "engine/planning/plan_maps.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"

namespace skywatch::planning {
namespace {

constexpr int kMapPixels = 600;  // the map's side, at least
constexpr int kMargin = 40;
constexpr int kBarWidth = 24;
constexpr int kLegendWidth = 170;
const cv::Scalar kBlind(110, 110, 110);
const cv::Scalar kText(20, 20, 20);

std::string Format(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// Colour of a bound on the slice's log scale [lo, hi]: OpenCV's VIRIDIS,
// dark (accurate) to yellow (coarse).
class LogColours {
 public:
  LogColours(double lo, double hi) : lo_(std::log10(lo)), hi_(std::log10(std::max(hi, lo * 1.01))) {
    cv::Mat ramp(256, 1, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
    cv::applyColorMap(ramp, lut_, cv::COLORMAP_VIRIDIS);
  }
  double Fraction(double value) const {
    return std::clamp((std::log10(value) - lo_) / (hi_ - lo_), 0.0, 1.0);
  }
  cv::Vec3b Colour(double fraction) const {
    return lut_.at<cv::Vec3b>(static_cast<int>(std::lround(fraction * 255.0)));
  }
  cv::Vec3b Of(double value) const { return Colour(Fraction(value)); }
  double ValueAt(double fraction) const { return std::pow(10.0, lo_ + fraction * (hi_ - lo_)); }

 private:
  double lo_, hi_;
  cv::Mat lut_;
};

void Label(cv::Mat* image, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat RenderSliceMap(const AltitudeSlice& slice, const GridFrame& grid, double pixel_sigma_px,
                       const MapMarks& marks) {
  const int cell_px = std::max(1, (kMapPixels + grid.n - 1) / grid.n);
  const int side = cell_px * grid.n;
  cv::Mat image(side + 2 * kMargin + 20, side + 2 * kMargin + kLegendWidth, CV_8UC3,
                cv::Scalar(255, 255, 255));
  const cv::Rect map_area(kMargin, kMargin + 20, side, side);
  const double lo = slice.rms.count > 0 ? slice.rms.min : 1.0;
  const double hi = slice.rms.count > 0 ? slice.rms.max : 10.0;
  const LogColours colours(lo, hi);

  cv::Mat map = image(map_area);
  for (int j = 0; j < grid.n; ++j) {
    for (int i = 0; i < grid.n; ++i) {
      const auto& bound = slice.bound_rms_m[static_cast<std::size_t>(j) * grid.n + i];
      const cv::Scalar colour = bound ? cv::Scalar(colours.Of(*bound)) : kBlind;
      // Row j = 0 is the southernmost: drawn at the bottom (north up).
      const cv::Rect cell(i * cell_px, (grid.n - 1 - j) * cell_px, cell_px, cell_px);
      cv::rectangle(map, cell, colour, cv::FILLED);
    }
  }
  const auto to_pixel = [&](const Eigen::Vector3d& p) {
    const double u = (p.x() - grid.x_min) / grid.step_m * cell_px;
    const double v = side - (p.y() - grid.y_min) / grid.step_m * cell_px;
    return cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  };
  for (const Eigen::Vector3d& c : marks.cameras) {
    cv::circle(map, to_pixel(c), 5, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::circle(map, to_pixel(c), 5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  if (marks.suggested) {
    cv::circle(map, to_pixel(*marks.suggested), 9, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  }
  cv::rectangle(image, map_area, kText, 1);

  Label(&image,
        "altitude " + Format(slice.altitude_m, "%.4g") + " m: position error bound, RMS (m), " +
            Format(pixel_sigma_px, "%.3g") + " px noise",
        cv::Point(kMargin, 24), 0.55);
  const double extent = grid.step_m * grid.n;
  Label(&image,
        "x " + Format(grid.x_min, "%.0f") + " .. " + Format(grid.x_min + extent, "%.0f") +
            " m (east), y " + Format(grid.y_min, "%.0f") + " .. " +
            Format(grid.y_min + extent, "%.0f") + " m (north up)",
        cv::Point(kMargin, map_area.br().y + 22));

  // Colour bar: bottom = most accurate; five ticks in metres.
  const int bar_x = map_area.br().x + 20;
  const int bar_height = side - 140;  // the legend below it
  for (int y = 0; y < bar_height; ++y) {
    const double fraction = 1.0 - static_cast<double>(y) / std::max(1, bar_height - 1);
    cv::line(image, cv::Point(bar_x, map_area.y + y), cv::Point(bar_x + kBarWidth, map_area.y + y),
             cv::Scalar(colours.Colour(fraction)));
  }
  cv::rectangle(image, cv::Rect(bar_x, map_area.y, kBarWidth, bar_height), kText, 1);
  for (int t = 0; t <= 4; ++t) {
    const double fraction = t / 4.0;
    const int y = map_area.y + static_cast<int>(std::lround((1.0 - fraction) * (bar_height - 1)));
    cv::line(image, cv::Point(bar_x + kBarWidth, y), cv::Point(bar_x + kBarWidth + 5, y), kText);
    Label(&image, Format(colours.ValueAt(fraction), "%.3g") + " m",
          cv::Point(bar_x + kBarWidth + 8, y + 5));
  }
  int legend_y = map_area.br().y - 104;
  cv::rectangle(image, cv::Rect(bar_x, legend_y, 14, 14), kBlind, cv::FILLED);
  Label(&image, "blind (< 2 views)", cv::Point(bar_x + 20, legend_y + 12));
  legend_y += 22;
  cv::circle(image, cv::Point(bar_x + 7, legend_y + 7), 5, cv::Scalar(255, 255, 255), cv::FILLED,
             cv::LINE_AA);
  cv::circle(image, cv::Point(bar_x + 7, legend_y + 7), 5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  Label(&image, "camera", cv::Point(bar_x + 20, legend_y + 12));
  legend_y += 22;
  if (marks.suggested) {
    cv::circle(image, cv::Point(bar_x + 7, legend_y + 7), 7, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    Label(&image, "one more camera", cv::Point(bar_x + 20, legend_y + 12));
  }
  legend_y += 22;
  Label(&image, "blind " + Format(100.0 * slice.blind_fraction, "%.1f") + " %",
        cv::Point(bar_x, legend_y + 12));
  if (slice.rms.count > 0)
    Label(&image, "median " + Format(slice.rms.median, "%.3g") + " m",
          cv::Point(bar_x, legend_y + 32));
  return image;
}

void WritePng(const std::string& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path + ": cannot encode the PNG");
  WriteFileAtomically(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace skywatch::planning
