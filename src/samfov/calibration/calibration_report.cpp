#include "samfov/calibration/calibration_report.hpp"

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

cv::Scalar viewColour(std::size_t i) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<double>((i * 37) % 180), 220, 230));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

/// Residual vectors magnified so that the largest is ~40 px long.
cv::Mat residualPlot(int width, int height, const std::vector<std::vector<Eigen::Vector2d>>& points,
                     const std::vector<std::vector<Eigen::Vector2d>>& residuals) {
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_norm = 1e-9;
  for (const auto& view : residuals)
    for (const auto& r : view) max_norm = std::max(max_norm, r.norm());
  const double scale = 40.0 / max_norm;
  for (std::size_t v = 0; v < points.size(); ++v) {
    for (std::size_t i = 0; i < points[v].size() && i < residuals[v].size(); ++i) {
      const cv::Point2d p(points[v][i].x(), points[v][i].y());
      const cv::Point2d q = p + scale * cv::Point2d(residuals[v][i].x(), residuals[v][i].y());
      cv::circle(canvas, p, 1, cv::Scalar(80, 80, 80), cv::FILLED, cv::LINE_AA);
      cv::arrowedLine(canvas, p, q, viewColour(v), 1, cv::LINE_AA, 0, 0.2);
    }
  }
  std::ostringstream label;
  label << "residuals x" << std::fixed << std::setprecision(1) << scale << " (max "
        << std::setprecision(3) << max_norm << " px)";
  cv::putText(canvas, label.str(), cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return canvas;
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

std::string num(double v, int precision = 4) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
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

  // Corner coverage.
  cv::Mat coverage(c.height, c.width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::vector<Eigen::Vector2d>> points, residuals;
  for (std::size_t v = 0; v < result.views.size(); ++v) {
    const auto& view = result.views[v];
    for (const auto& p : view.uv) {
      const cv::Scalar colour = view.used ? viewColour(v) : cv::Scalar(0, 0, 255);
      cv::circle(coverage, cv::Point2d(p.x(), p.y()), 3, colour, view.used ? cv::FILLED : 1,
                 cv::LINE_AA);
    }
    if (view.used) {
      points.push_back(view.uv);
      residuals.push_back(view.residual);
    }
  }
  cv::putText(coverage, "corner coverage (" + std::to_string(result.used_views) + " views)",
              cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  writePng(dir + "/coverage.png", coverage);
  writePng(dir + "/residuals.png", residualPlot(c.width, c.height, points, residuals));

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
  std::vector<std::vector<Eigen::Vector2d>> points, residuals;
  for (const auto& v : result.views) {
    if (!v.used) continue;
    points.push_back(v.uv);
    residuals.push_back(v.residual);
  }
  writePng(dir + "/residuals.png",
           residualPlot(camera.width > 0 ? camera.width : 640,
                        camera.height > 0 ? camera.height : 480, points, residuals));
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
