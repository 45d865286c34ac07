#include "samfov/calibration/calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

std::string baseName(const std::string& path) { return fs::path(path).filename().string(); }

/// Opens `path` and writes the standard keys of camera_io.hpp (the layout saveCameraCalibration
/// writes, so loadCameraCalibration reads it); the extrinsic key only when `with_extrinsics`.
/// The caller appends its own keys. (saveCameraCalibration takes scalar extras only, and a
/// FileStorage APPEND would start a second YAML document.)
cv::FileStorage openCalibrationFile(const std::string& path, const CameraModel& cam,
                                    bool with_extrinsics) {
  // The folder of --out is made as --report's is (e.g. runs/visp/cam.yaml on a fresh clone).
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception&) {
    throw Error(path, "cannot open for writing");
  }
  if (!fs.isOpened()) throw Error(path, "cannot open for writing");
  if (!cam.name.empty()) fs << "camera_name" << cam.name;
  fs << "image_width" << cam.width << "image_height" << cam.height;
  fs << "camera_matrix"
     << (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  fs << "distortion_coefficients"
     << (cv::Mat_<double>(1, 5) << cam.distortion[0], cam.distortion[1], cam.distortion[2],
         cam.distortion[3], cam.distortion[4]);
  if (with_extrinsics) {
    cv::Mat T;
    cv::eigen2cv(Eigen::Matrix4d(cam.T_mount_C.matrix()), T);
    fs << (cam.mount_frame == "lwr_flange" ? "T_F_C" : "T_B_C") << T;
    fs << "mount_frame" << cam.mount_frame;
  }
  return fs;
}

cv::Mat poseMat(const Eigen::Isometry3d& T) {
  cv::Mat m;
  cv::eigen2cv(Eigen::Matrix4d(T.matrix()), m);
  return m;
}

void makeDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir, "cannot create the report folder: " + ec.message());
}

std::ofstream openText(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(path, "cannot write");
  return out;
}

void writePng(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path, "cannot write the image");
}

std::string num(double v, int precision = 4) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
}

// ---- Report plots -------------------------------------------------------------------------------
// The sensor rectangle is drawn 1:1 (one canvas pixel per image pixel) inside margins that hold
// the title, the axes and, on the right, a legend naming every colour and marker.

/// How a view's points are drawn. Red is kept for the two problem marks.
enum class ViewMark {
  kUsed,     // filled dots in the view's colour
  kFlagged,  // red crosses: an outlier view that the solve still used
  kDropped,  // red open circles: detected but left out of the solve
};

struct PlotView {
  std::string name;
  std::string status;  // the result's ("ok", "outlier", "dropped", ...)
  ViewMark mark = ViewMark::kUsed;
  std::size_t colour = 0;  // palette index: the view's index in the result
  double rms_px = -1.0;    // < 0: none
  std::vector<Eigen::Vector2d> uv;
  std::vector<Eigen::Vector2d> residual;  // detected - projected; empty: no arrows
};

struct PlotInput {
  int width = 0;  // sensor, px
  int height = 0;
  bool size_assumed = false;  // the camera file had no image size
  std::string setup;          // "intrinsics", "hand-eye", "eye-to-hand"
  std::vector<PlotView> views;
  std::vector<std::string> not_found;  // images without usable points (not drawn)
  double median_rms_px = 0.0;
};

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kRed(0, 0, 255);
const cv::Scalar kGrey(110, 110, 110);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.42;
constexpr int kLineHeight = 17;
constexpr int kMarginLeft = 72, kMarginTop = 46, kMarginBottom = 58, kLegendGap = 26;
constexpr int kLegendWidth = 400;
constexpr std::size_t kMaxListedViews = 24;
constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
constexpr double kFlagFactor = 3.0;

/// Per-view colours: hues from 40 deg (orange) to 300 deg (violet), never red, so that red
/// marks only flagged or dropped views (blends of two view colours are not red either).
cv::Scalar viewColour(std::size_t i) {
  const double hue = 20.0 + static_cast<double>((i * 37) % 131);  // OpenCV hue 0..180
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 230, 205));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

/// Smallest (ceil) or largest (floor) 1, 2 or 5 times a power of ten on the given side of x > 0.
double niceNumber(double x, bool ceil) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double steps[4] = {1.0, 2.0, 5.0, 10.0};
  if (ceil) {
    for (double s : steps)
      if (s * p >= x * (1 - 1e-12)) return s * p;
    return 10 * p;
  }
  for (int i = 3; i >= 0; --i)
    if (steps[i] * p <= x * (1 + 1e-12)) return steps[i] * p;
  return p;
}

std::string shortNum(double v) {
  std::ostringstream out;
  out << std::setprecision(3) << v;
  return out.str();
}

/// Sub-pixel canvas point of image point (u, v) (drawn with shift kShift).
cv::Point subPoint(cv::Point origin, double u, double v) {
  return {static_cast<int>(std::lround((origin.x + u) * (1 << kShift))),
          static_cast<int>(std::lround((origin.y + v) * (1 << kShift)))};
}

void drawCross(cv::Mat& canvas, cv::Point origin, const Eigen::Vector2d& p, double r,
               const cv::Scalar& colour) {
  cv::line(canvas, subPoint(origin, p.x() - r, p.y() - r), subPoint(origin, p.x() + r, p.y() + r),
           colour, 2, cv::LINE_AA, kShift);
  cv::line(canvas, subPoint(origin, p.x() - r, p.y() + r), subPoint(origin, p.x() + r, p.y() - r),
           colour, 2, cv::LINE_AA, kShift);
}

void drawPointMark(cv::Mat& canvas, cv::Point origin, const Eigen::Vector2d& p, ViewMark mark,
                   const cv::Scalar& colour, int radius) {
  switch (mark) {
    case ViewMark::kUsed:
      cv::circle(canvas, subPoint(origin, p.x(), p.y()), radius << kShift, colour, cv::FILLED,
                 cv::LINE_AA, kShift);
      break;
    case ViewMark::kFlagged:
      drawCross(canvas, origin, p, radius + 1.0, kRed);
      break;
    case ViewMark::kDropped:
      cv::circle(canvas, subPoint(origin, p.x(), p.y()), (radius + 1) << kShift, kRed, 1,
                 cv::LINE_AA, kShift);
      break;
  }
}

void putLabel(cv::Mat& canvas, const std::string& text, cv::Point at,
              const cv::Scalar& colour = kBlack, double scale = kFontScale) {
  cv::putText(canvas, text, at, kFont, scale, colour, 1, cv::LINE_AA);
}

int textWidth(const std::string& text, double scale = kFontScale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline).width;
}

/// `text` cut in the middle ("a..z") until it fits `max_px`.
std::string fitText(std::string text, int max_px) {
  while (text.size() > 8 && textWidth(text) > max_px) {
    const std::size_t mid = text.size() / 2;
    text.erase(mid - 1, 3);
    text.insert(mid - 1, "..");
  }
  return text;
}

/// One legend line: a swatch (what the plot draws) and its meaning.
struct LegendItem {
  enum class Swatch { kNone, kDot, kCross, kOpenCircle, kBorder, kArrow, kScaleBar } swatch;
  cv::Scalar colour;
  std::string text;
  int arrow_px = 0;  // kArrow, kScaleBar: drawn length
};

/// The views' entries: flagged and dropped ones first and always, then the others up to the cap.
std::vector<LegendItem> viewLegend(const PlotInput& in) {
  std::vector<LegendItem> items;
  using S = LegendItem::Swatch;
  auto rms = [](const PlotView& v) {
    return v.rms_px >= 0 ? " (rms " + num(v.rms_px, 3) + " px)" : std::string();
  };
  bool any_flagged = false;
  for (const PlotView& v : in.views) {
    if (v.mark == ViewMark::kFlagged) {
      items.push_back({S::kCross, kRed, "flagged: " + baseName(v.name) + rms(v), 0});
      any_flagged = true;
    } else if (v.mark == ViewMark::kDropped) {
      items.push_back(
          {S::kOpenCircle, kRed, "not used (" + v.status + "): " + baseName(v.name) + rms(v), 0});
    }
  }
  if (any_flagged) {
    items.push_back({S::kNone, kRed,
                     "  = view rms > " + shortNum(kFlagFactor) + " x the median " +
                         num(in.median_rms_px, 3) + " px;",
                     0});
    items.push_back({S::kNone, kRed, "  still used in the solve", 0});
  }
  std::size_t listed = 0, unlisted = 0;
  for (const PlotView& v : in.views) {
    if (v.mark != ViewMark::kUsed) continue;
    if (listed < kMaxListedViews) {
      items.push_back({S::kDot, viewColour(v.colour), baseName(v.name) + rms(v), 0});
      ++listed;
    } else {
      ++unlisted;
    }
  }
  if (unlisted > 0) {
    items.push_back({S::kNone, kBlack, "+ " + std::to_string(unlisted) + " more views", 0});
  }
  if (!in.not_found.empty()) {
    std::string names;
    for (std::size_t i = 0; i < in.not_found.size() && i < 3; ++i)
      names += (i ? ", " : ": ") + baseName(in.not_found[i]);
    if (in.not_found.size() > 3) names += ", ...";
    items.push_back({S::kNone, kBlack,
                     "no usable detection in " + std::to_string(in.not_found.size()) + names, 0});
  }
  return items;
}

void drawLegend(cv::Mat& canvas, cv::Point at, const std::vector<LegendItem>& items) {
  using S = LegendItem::Swatch;
  putLabel(canvas, "legend", at, kBlack, 0.5);
  int y = at.y + kLineHeight + 4;
  const int text_x = at.x + 34;
  const int max_text = kLegendWidth - 40;
  for (const LegendItem& item : items) {
    const cv::Point mid(at.x + 12, y - 5);
    switch (item.swatch) {
      case S::kNone:
        break;
      case S::kDot:
        cv::circle(canvas, mid, 4, item.colour, cv::FILLED, cv::LINE_AA);
        break;
      case S::kCross:
        cv::line(canvas, mid + cv::Point(-4, -4), mid + cv::Point(4, 4), item.colour, 2,
                 cv::LINE_AA);
        cv::line(canvas, mid + cv::Point(-4, 4), mid + cv::Point(4, -4), item.colour, 2,
                 cv::LINE_AA);
        break;
      case S::kOpenCircle:
        cv::circle(canvas, mid, 4, item.colour, 1, cv::LINE_AA);
        break;
      case S::kBorder:
        cv::rectangle(canvas, mid + cv::Point(-10, -6), mid + cv::Point(10, 6), item.colour, 2);
        break;
      case S::kArrow:
        cv::arrowedLine(canvas, mid + cv::Point(-10, 0), mid + cv::Point(10, 0), item.colour, 1,
                        cv::LINE_AA, 0, 0.3);
        break;
      case S::kScaleBar: {
        const cv::Point a(at.x, y - 5), b(at.x + item.arrow_px, y - 5);
        cv::arrowedLine(canvas, a, b, item.colour, 1, cv::LINE_AA, 0, 8.0 / item.arrow_px);
        cv::line(canvas, a + cv::Point(0, -4), a + cv::Point(0, 4), item.colour, 1);
        putLabel(canvas, fitText(item.text, kLegendWidth - item.arrow_px - 10),
                 cv::Point(b.x + 8, y));
        y += kLineHeight;
        continue;
      }
    }
    putLabel(canvas, fitText(item.text, max_text), cv::Point(text_x, y),
             item.swatch == S::kCross || item.swatch == S::kOpenCircle ? kRed : kBlack);
    y += kLineHeight;
  }
}

/// A white canvas around the sensor rectangle with room for `legend_lines`; `origin` receives the
/// canvas pixel of image pixel (0, 0).
cv::Mat makeCanvas(const PlotInput& in, std::size_t legend_lines, cv::Point* origin) {
  *origin = cv::Point(kMarginLeft, kMarginTop);
  const int width = kMarginLeft + in.width + kLegendGap + kLegendWidth;
  const int height = std::max(kMarginTop + in.height + kMarginBottom,
                              kMarginTop + static_cast<int>(legend_lines + 2) * kLineHeight + 10);
  return cv::Mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
}

/// Title, the sensor border (2 px, just outside the image's pixels, so its inside is exactly
/// width x height) with its size, and px axes with ticks at the pixel centres.
void drawFrame(cv::Mat& canvas, cv::Point origin, const PlotInput& in, const std::string& title) {
  putLabel(canvas, title, cv::Point(10, 20), kBlack, 0.5);
  const std::string size = std::to_string(in.width) + " x " + std::to_string(in.height) + " px";
  putLabel(canvas,
           "sensor " + size + (in.size_assumed ? " (assumed: no size in the camera file)" : ""),
           cv::Point(origin.x, origin.y - 8), kBlack);
  cv::rectangle(canvas, origin - cv::Point(2, 2), origin + cv::Point(in.width + 1, in.height + 1),
                kBlack, 1);
  cv::rectangle(canvas, origin - cv::Point(1, 1), origin + cv::Point(in.width, in.height), kBlack,
                1);
  const double step = niceNumber(std::max(in.width, in.height) / 7.0, true);
  for (double u = 0; u <= in.width - 1; u += step) {
    const int x = origin.x + static_cast<int>(u);
    const int y = origin.y + in.height + 2;
    cv::line(canvas, cv::Point(x, y), cv::Point(x, y + 5), kBlack, 1);
    const std::string label = shortNum(u);
    putLabel(canvas, label, cv::Point(x - textWidth(label) / 2, y + 19));
  }
  for (double v = 0; v <= in.height - 1; v += step) {
    const int y = origin.y + static_cast<int>(v);
    const int x = origin.x - 2;
    cv::line(canvas, cv::Point(x - 5, y), cv::Point(x, y), kBlack, 1);
    const std::string label = shortNum(v);
    putLabel(canvas, label, cv::Point(x - 8 - textWidth(label), y + 5));
  }
  const std::string u_label = "u [px] (OpenCV: (0, 0) is the centre of the top-left pixel)";
  putLabel(canvas, u_label,
           cv::Point(origin.x + (in.width - textWidth(u_label)) / 2, origin.y + in.height + 44));
  // v label, turned by 90 degrees: drawn on a strip and rotated into the left margin.
  const std::string v_label = "v [px]";
  cv::Mat strip(22, textWidth(v_label) + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  putLabel(strip, v_label, cv::Point(2, 16));
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = origin.y + (in.height - turned.rows) / 2;
  if (top >= 0 && top + turned.rows <= canvas.rows) {
    turned.copyTo(canvas(cv::Rect(4, top, turned.cols, turned.rows)));
  }
}

LegendItem borderItem(const PlotInput& in) {
  return {LegendItem::Swatch::kBorder, kBlack,
          "sensor border: " + std::to_string(in.width) + " x " + std::to_string(in.height) +
              " px image",
          0};
}

/// coverage.png: every detected point over the sensor, one colour per view.
cv::Mat coveragePlot(const PlotInput& in) {
  std::vector<LegendItem> items = {borderItem(in)};
  for (LegendItem& item : viewLegend(in)) items.push_back(std::move(item));
  cv::Point origin;
  cv::Mat canvas = makeCanvas(in, items.size(), &origin);
  std::size_t used = 0;
  for (const PlotView& v : in.views) used += v.mark != ViewMark::kDropped;
  drawFrame(canvas, origin, in,
            "target coverage (" + in.setup + "): detected points of " + std::to_string(used) +
                " used views");
  // Problem views last, so their marks stay visible on top.
  for (ViewMark pass : {ViewMark::kUsed, ViewMark::kDropped, ViewMark::kFlagged}) {
    for (const PlotView& v : in.views) {
      if (v.mark != pass) continue;
      for (const Eigen::Vector2d& p : v.uv)
        drawPointMark(canvas, origin, p, v.mark, viewColour(v.colour), 3);
    }
  }
  drawLegend(canvas, cv::Point(origin.x + in.width + kLegendGap, kMarginTop), items);
  return canvas;
}

/// residuals.png: residual vectors (detected - projected) from each detected point, magnified by
/// a 1-2-5 factor that makes the 95th percentile of the unflagged views' residuals at most 25 px
/// long (an outlier view must not shrink every other arrow to nothing); longer arrows are cut at
/// kMaxArrowPx and the legend says so. A scale bar in the legend gives the length of N px.
cv::Mat residualPlot(const PlotInput& in) {
  constexpr double kMaxArrowPx = 75.0;
  double max_norm = 0.0, sum_sq = 0.0;
  std::size_t count = 0, used = 0;
  std::vector<double> typical;
  for (const PlotView& v : in.views) {
    used += !v.residual.empty();
    for (const Eigen::Vector2d& r : v.residual) {
      max_norm = std::max(max_norm, r.norm());
      sum_sq += r.squaredNorm();
      ++count;
      if (v.mark == ViewMark::kUsed) typical.push_back(r.norm());
    }
  }
  if (typical.empty()) {
    for (const PlotView& v : in.views)
      for (const Eigen::Vector2d& r : v.residual) typical.push_back(r.norm());
  }
  double p95 = 0.0;
  if (!typical.empty()) {
    const std::size_t k = std::min(typical.size() - 1, typical.size() * 95 / 100);
    std::nth_element(typical.begin(), typical.begin() + k, typical.end());
    p95 = typical[k];
  }
  const double scale = niceNumber(25.0 / std::max(p95, 1e-6), false);
  const double bar_px_value = niceNumber(50.0 / scale, false);  // residual of the scale bar
  const bool cut = max_norm * scale > kMaxArrowPx;
  using S = LegendItem::Swatch;
  std::vector<LegendItem> items = {
      borderItem(in),
      {S::kDot, kGrey, "detected point", 0},
      {S::kArrow, kBlack, "residual detected - projected, drawn x " + shortNum(scale), 0},
      {S::kScaleBar, kBlack, "= " + shortNum(bar_px_value) + " px residual",
       static_cast<int>(std::lround(bar_px_value * scale))},
      {S::kNone, kBlack,
       "max " + num(max_norm, 3) + " px, rms " + num(count ? std::sqrt(sum_sq / count) : 0.0, 3) +
           " px over " + std::to_string(used) + " views",
       0},
      {S::kNone, kBlack, "arrow colour = view:", 0}};
  if (cut) {
    items.insert(items.begin() + 5,
                 {S::kNone, kBlack, "arrows over " + shortNum(kMaxArrowPx) + " px are cut", 0});
  }
  for (LegendItem& item : viewLegend(in)) items.push_back(std::move(item));
  cv::Point origin;
  cv::Mat canvas = makeCanvas(in, items.size(), &origin);
  drawFrame(canvas, origin, in,
            "reprojection residuals (" + in.setup + "), magnified x " + shortNum(scale));
  for (ViewMark pass : {ViewMark::kUsed, ViewMark::kDropped, ViewMark::kFlagged}) {
    for (const PlotView& v : in.views) {
      if (v.mark != pass) continue;
      const cv::Scalar colour = v.mark == ViewMark::kUsed ? viewColour(v.colour) : kRed;
      for (std::size_t i = 0; i < v.uv.size(); ++i) {
        const Eigen::Vector2d& p = v.uv[i];
        if (v.mark == ViewMark::kUsed) {
          cv::circle(canvas, subPoint(origin, p.x(), p.y()), 1 << kShift, kGrey, cv::FILLED,
                     cv::LINE_AA, kShift);
        } else {
          drawPointMark(canvas, origin, p, v.mark, colour, 2);
        }
        if (i >= v.residual.size()) continue;
        Eigen::Vector2d d = scale * v.residual[i];
        if (d.norm() > kMaxArrowPx) d *= kMaxArrowPx / d.norm();
        const Eigen::Vector2d q = p + d;
        cv::arrowedLine(canvas, subPoint(origin, p.x(), p.y()), subPoint(origin, q.x(), q.y()),
                        colour, 1, cv::LINE_AA, kShift, 0.2);
      }
    }
  }
  drawLegend(canvas, cv::Point(origin.x + in.width + kLegendGap, kMarginTop), items);
  return canvas;
}

double medianRms(const std::vector<double>& rms) {
  if (rms.empty()) return 0.0;
  std::vector<double> sorted = rms;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return sorted[sorted.size() / 2];  // the upper median, as calibrateIntrinsics
}

/// The hand-eye views as plotted. calibrateHandEye flags no view, so the report flags a used view
/// over kFlagFactor x the median view RMS (calibrateIntrinsics' default outlier rule).
PlotInput handEyePlotInput(const HandEyeResult& result, const CameraModel& camera) {
  PlotInput plot;
  plot.size_assumed = camera.width <= 0 || camera.height <= 0;
  plot.width = plot.size_assumed ? 640 : camera.width;
  plot.height = plot.size_assumed ? 480 : camera.height;
  plot.setup = result.setup == HandEyeSetup::kEyeInHand ? "hand-eye" : "eye-to-hand";
  std::vector<double> used_rms;
  for (const auto& v : result.views)
    if (v.used) used_rms.push_back(v.rms_px);
  plot.median_rms_px = medianRms(used_rms);
  for (std::size_t i = 0; i < result.views.size(); ++i) {
    const HandEyeViewResult& v = result.views[i];
    if (!v.used || v.uv.empty()) {
      plot.not_found.push_back(v.name);
      continue;
    }
    PlotView pv;
    pv.name = v.name;
    pv.status = v.status;
    pv.colour = i;
    pv.rms_px = v.rms_px;
    pv.uv = v.uv;
    pv.residual = v.residual;
    pv.mark = v.rms_px > kFlagFactor * plot.median_rms_px ? ViewMark::kFlagged : ViewMark::kUsed;
    plot.views.push_back(std::move(pv));
  }
  return plot;
}

void perViewTables(const std::string& dir, const std::vector<std::string>& header,
                   const std::vector<std::vector<std::string>>& rows) {
  std::ofstream csv = openText(dir + "/per_view_errors.csv");
  std::ofstream md = openText(dir + "/per_view_errors.md");
  for (std::size_t i = 0; i < header.size(); ++i) {
    csv << (i ? "," : "") << header[i];
    md << "| " << header[i] << " ";
  }
  csv << "\n";
  md << "|\n";
  for (std::size_t i = 0; i < header.size(); ++i) md << "|---";
  md << "|\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      csv << (i ? "," : "") << row[i];
      md << "| " << row[i] << " ";
    }
    csv << "\n";
    md << "|\n";
  }
}

std::string poseLine(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d tu = thetaUFromRotation(T.linear()) * 180.0 / M_PI;
  std::ostringstream out;
  out << "t = [" << num(T.translation().x(), 6) << ", " << num(T.translation().y(), 6) << ", "
      << num(T.translation().z(), 6) << "] m, theta-u = [" << num(tu.x()) << ", " << num(tu.y())
      << ", " << num(tu.z()) << "] deg";
  return out.str();
}

}  // namespace

void saveIntrinsicCalibration(const std::string& path, const IntrinsicResult& result,
                              const std::string& camera_name) {
  CameraModel cam = result.camera;
  cam.name = camera_name;
  cv::FileStorage fs = openCalibrationFile(path, cam, false);
  fs << "rms_px" << result.rms_px << "opencv_rms_px" << result.opencv_rms_px;
  fs << "num_views_used" << result.used_views;
  fs << "num_views_total" << static_cast<int>(result.views.size());
  fs << "calibration_flags" << result.flags;
  fs << "intrinsics_stddev" << cv::Mat(1, 9, CV_64F, const_cast<double*>(result.stddev.data()));
  fs << "per_view_images"
     << "[";
  for (const auto& v : result.views) fs << baseName(v.name);
  fs << "]";
  fs << "per_view_status"
     << "[";
  for (const auto& v : result.views) fs << v.status;
  fs << "]";
  fs << "per_view_rms_px"
     << "[";
  for (const auto& v : result.views) fs << (v.used ? v.rms_px : -1.0);
  fs << "]";
}

void saveHandEyeCalibration(const std::string& path, const CameraModel& camera,
                            const HandEyeResult& result) {
  CameraModel cam = camera;
  cam.T_mount_C = result.X;
  const bool in_hand = result.setup == HandEyeSetup::kEyeInHand;
  cam.mount_frame = in_hand ? "lwr_flange" : "platform";
  cv::FileStorage fs = openCalibrationFile(path, cam, true);
  fs << "rms_px" << result.rms_px;
  fs << "num_views_used" << result.used_views;
  fs << "num_views_total" << static_cast<int>(result.views.size());
  fs << "consistency_rotation_rms_deg" << result.consistency.rotation_rms_deg;
  fs << "consistency_translation_rms_m" << result.consistency.translation_rms_m;
  fs << "hand_eye_setup" << (in_hand ? "eye-in-hand" : "eye-to-hand");
  fs << (in_hand ? "T_B_T" : "T_E_T") << poseMat(result.Y);
  Eigen::Matrix<double, 1, 6> xs = result.X_sigma.transpose(), ys = result.Y_sigma.transpose();
  cv::Mat xm, ym;
  cv::eigen2cv(xs, xm);
  cv::eigen2cv(ys, ym);
  fs << "extrinsics_sigma" << xm;  // rotation rad (right perturbation), translation m; 1 sigma
  fs << "target_pose_sigma" << ym;
  fs << "method" << handEyeMethodName(result.method);
  fs << "refined" << static_cast<int>(result.refined);
  fs << "refinement_start" << handEyeMethodName(result.best_start);
  fs << "per_view_images"
     << "[";
  for (const auto& v : result.views) fs << baseName(v.name);
  fs << "]";
  fs << "per_view_status"
     << "[";
  for (const auto& v : result.views) fs << v.status;
  fs << "]";
  fs << "per_view_rms_px"
     << "[";
  for (const auto& v : result.views) fs << (v.used ? v.rms_px : -1.0);
  fs << "]";
}

void writeIntrinsicReport(const std::string& dir, const IntrinsicResult& result,
                          const CalibrationTarget& target) {
  makeDir(dir);
  std::vector<std::vector<std::string>> rows;
  for (const auto& v : result.views) {
    rows.push_back({baseName(v.name), v.status, std::to_string(v.point_count),
                    v.used ? num(v.rms_px) : std::string("")});
  }
  perViewTables(dir, {"image", "status", "points", "rms_px"}, rows);

  const CameraModel& c = result.camera;
  std::ofstream md = openText(dir + "/report.md");
  md << "# Intrinsic calibration\n\n";
  md << "- target: " << target.describe() << "\n";
  md << "- image size: " << c.width << " x " << c.height << "\n";
  md << "- views used: " << result.used_views << " of " << result.views.size() << "\n";
  md << "- flags: " << result.flags << "\n";
  md << "- RMS: " << num(result.rms_px) << " px (cv::calibrateCamera: " << num(result.opencv_rms_px)
     << " px)\n\n";
  md << "| parameter | value | 1-sigma |\n|---|---|---|\n";
  const char* names[9] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  const double values[9] = {c.fx,
                            c.fy,
                            c.cx,
                            c.cy,
                            c.distortion[0],
                            c.distortion[1],
                            c.distortion[2],
                            c.distortion[3],
                            c.distortion[4]};
  for (int i = 0; i < 9; ++i)
    md << "| " << names[i] << " | " << num(values[i], 6) << " | " << num(result.stddev[i], 6)
       << " |\n";
  md << "\nStandard deviations from the Jacobian at the solution, scaled by the residual "
        "variance.\n";
  if (!result.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const auto& w : result.warnings) md << "- " << w << "\n";
  }
  md << "\nFiles: per_view_errors.csv/.md, coverage.png, residuals.png, undistorted.png\n";

  PlotInput plot;
  plot.width = c.width;
  plot.height = c.height;
  plot.setup = "intrinsics";
  std::vector<double> used_rms;
  for (const auto& view : result.views)
    if (view.used) used_rms.push_back(view.rms_px);
  plot.median_rms_px = medianRms(used_rms);
  for (std::size_t i = 0; i < result.views.size(); ++i) {
    const IntrinsicViewResult& view = result.views[i];
    if (view.uv.empty()) {
      plot.not_found.push_back(view.name);
      continue;
    }
    PlotView pv;
    pv.name = view.name;
    pv.status = view.status;
    pv.colour = i;
    pv.uv = view.uv;
    if (view.used) {
      // calibrateIntrinsics flags a kept view over outlier_factor x the median as "outlier".
      pv.mark = view.status == "outlier" ? ViewMark::kFlagged : ViewMark::kUsed;
      pv.rms_px = view.rms_px;
      pv.residual = view.residual;
    } else {
      pv.mark = ViewMark::kDropped;
    }
    plot.views.push_back(std::move(pv));
  }
  writePng(dir + "/coverage.png", coveragePlot(plot));
  writePng(dir + "/residuals.png", residualPlot(plot));

  // Undistorted preview of the first used view.
  for (const auto& view : result.views) {
    if (!view.used) continue;
    const cv::Mat image = cv::imread(view.name, cv::IMREAD_COLOR);
    if (image.empty()) break;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    const cv::Mat dist = (cv::Mat_<double>(1, 5) << c.distortion[0], c.distortion[1],
                          c.distortion[2], c.distortion[3], c.distortion[4]);
    cv::Mat undistorted, both;
    cv::undistort(image, undistorted, K, dist);
    cv::hconcat(image, undistorted, both);
    cv::putText(both, "original: " + baseName(view.name), cv::Point(10, 20),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    cv::putText(both, "undistorted", cv::Point(image.cols + 10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    writePng(dir + "/undistorted.png", both);
    break;
  }
}

void writeHandEyeReport(const std::string& dir, const HandEyeResult& result,
                        const CameraModel& camera) {
  makeDir(dir);
  std::vector<std::vector<std::string>> rows;
  for (const auto& v : result.views) {
    const bool u = v.used;
    rows.push_back({baseName(v.name), v.status, u ? num(v.rms_px) : "",
                    u ? num(v.closed_form_rms_px) : "", u ? num(v.pnp_rms_px) : "",
                    u ? num(v.robot_correction.head<3>().norm() * 180.0 / M_PI) : "",
                    u ? num(v.robot_correction.tail<3>().norm() * 1e3, 3) : ""});
  }
  perViewTables(dir,
                {"image", "status", "rms_px", "closed_form_rms_px", "pnp_rms_px",
                 "robot_correction_deg", "robot_correction_mm"},
                rows);
  const bool in_hand = result.setup == HandEyeSetup::kEyeInHand;
  std::ofstream md = openText(dir + "/report.md");
  md << "# " << (in_hand ? "Hand-eye (camera on the flange)" : "Eye-to-hand (camera on the base)")
     << " calibration\n\n";
  md << "- views used: " << result.used_views << " of " << result.views.size() << "\n";
  md << "- distinct rotation axes of the relative motions: " << result.distinct_rotation_axes
     << "\n";
  md << "- " << (in_hand ? "T_F_C" : "T_B_C") << ": " << poseLine(result.X) << "\n";
  md << "- " << (in_hand ? "T_B_T (target in the base)" : "T_E_T (target on the end effector)")
     << ": " << poseLine(result.Y) << "\n";
  md << "- reprojection RMS: " << num(result.rms_px)
     << " px (refined: " << (result.refined ? "yes" : "no")
     << ", kept start: " << handEyeMethodName(result.best_start) << ")\n";
  const double deg = 180.0 / M_PI;
  md << "- 3-sigma bounds of " << (in_hand ? "T_F_C" : "T_B_C") << ": rotation ["
     << num(3 * result.X_sigma[0] * deg) << ", " << num(3 * result.X_sigma[1] * deg) << ", "
     << num(3 * result.X_sigma[2] * deg) << "] deg, translation ["
     << num(3e3 * result.X_sigma[3], 3) << ", " << num(3e3 * result.X_sigma[4], 3) << ", "
     << num(3e3 * result.X_sigma[5], 3) << "] mm\n";
  md << "- 3-sigma bounds of the target pose: rotation [" << num(3 * result.Y_sigma[0] * deg)
     << ", " << num(3 * result.Y_sigma[1] * deg) << ", " << num(3 * result.Y_sigma[2] * deg)
     << "] deg, translation [" << num(3e3 * result.Y_sigma[3], 3) << ", "
     << num(3e3 * result.Y_sigma[4], 3) << ", " << num(3e3 * result.Y_sigma[5], 3) << "] mm\n";
  md << "- consistency (spread of the per-view target poses): rotation RMS "
     << num(result.consistency.rotation_rms_deg) << " deg (max "
     << num(result.consistency.rotation_max_deg) << "), translation RMS "
     << num(result.consistency.translation_rms_m * 1e3, 3) << " mm (max "
     << num(result.consistency.translation_max_m * 1e3, 3) << ")\n\n";
  md << "| closed form | RMS px | refined from it, RMS px | pose |\n|---|---|---|---|\n";
  for (const auto& cf : result.closed_forms) {
    md << "| " << handEyeMethodName(cf.method) << " | " << (cf.ok ? num(cf.rms_px) : "failed")
       << " | " << (result.refined && cf.ok ? num(cf.refined_rms_px) : "") << " | "
       << (cf.ok ? poseLine(cf.X) : "") << " |\n";
  }
  if (!result.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const auto& w : result.warnings) md << "- " << w << "\n";
  }
  const PlotInput plot = handEyePlotInput(result, camera);
  std::vector<std::string> flagged;
  for (const PlotView& v : plot.views) {
    if (v.mark == ViewMark::kFlagged)
      flagged.push_back(baseName(v.name) + ": view RMS " + num(v.rms_px, 3) + " px");
  }
  if (!flagged.empty()) {
    md << "\n## Flagged views\n\nView RMS over " << shortNum(kFlagFactor) << " x the median ("
       << num(plot.median_rms_px, 3)
       << " px); still used. Check the image and its robot pose, or leave it out.\n\n";
    for (const auto& f : flagged) md << "- flagged: " << f << "\n";
  }
  md << "\nFiles: per_view_errors.csv/.md, coverage.png, residuals.png\n";
  writePng(dir + "/coverage.png", coveragePlot(plot));
  writePng(dir + "/residuals.png", residualPlot(plot));
}

void writeFailureReport(const std::string& dir, const std::vector<std::string>& images,
                        const std::vector<std::string>& status, const std::string& error) {
  try {
    makeDir(dir);
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < images.size(); ++i)
      rows.push_back({baseName(images[i]), i < status.size() ? status[i] : ""});
    perViewTables(dir, {"image", "status"}, rows);
    std::ofstream md = openText(dir + "/report.md");
    md << "# Calibration failed\n\n" << error << "\n\nSee per_view_errors.md for each image.\n";
  } catch (const std::exception&) {
    // best effort: the caller reports the original error
  }
}

}  // namespace samfov
