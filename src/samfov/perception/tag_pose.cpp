#include "samfov/perception/tag_pose.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <opencv2/calib3d.hpp>

#include "samfov/model/scene.hpp"

namespace samfov {
namespace {

Eigen::Isometry3d poseFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R.at<double>(r, c);
    T.translation()(r) = tvec.at<double>(r);
  }
  return T;
}

}  // namespace

double tagReprojectionRms(const CameraModel& cam, const std::array<Eigen::Vector2d, 4>& corners,
                          double tag_size_m, const Eigen::Isometry3d& T_C_tag) {
  const auto object = tagCornersInTag(tag_size_m);
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d uv;
    if (!project(cam, T_C_tag * object[k], &uv)) return std::numeric_limits<double>::infinity();
    sum += (uv - corners[k]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

TagPose estimateTagPoseIppe(const CameraModel& cam, const std::array<Eigen::Vector2d, 4>& corners,
                            double tag_size_m) {
  TagPose out;
  if (!(tag_size_m > 0.0)) return out;
  // SOLVEPNP_IPPE_SQUARE wants the corners in this order: (-s/2, s/2), (s/2, s/2), (s/2, -s/2),
  // (-s/2, -s/2), exactly det->p's order in the tag frame.
  const auto object = tagCornersInTag(tag_size_m);
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
  for (int k = 0; k < 4; ++k) {
    object_points.emplace_back(object[k].x(), object[k].y(), object[k].z());
    // Undistort first, so IPPE sees a pinhole camera.
    const Eigen::Vector2d u = undistortPixel(cam, corners[k]);
    image_points.emplace_back(u.x(), u.y());
  }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(object_points, image_points, K, cv::noArray(), rvecs, tvecs, false,
                        cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return out;
  }
  double best = std::numeric_limits<double>::infinity();
  double second = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    const Eigen::Isometry3d T = poseFromRvecTvec(rvecs[i], tvecs[i]);
    const double rms = tagReprojectionRms(cam, corners, tag_size_m, T);
    if (rms < best) {
      second = best;
      best = rms;
      out.T_C_tag = T;
      out.valid = std::isfinite(rms);
    } else if (rms < second) {
      second = rms;
    }
  }
  out.reprojection_rms_px = best;
  out.alternative_rms_px = second;
  return out;
}

TagPose estimateTagPoseApriltag(const CameraModel& cam, const TagDetection& detection,
                                double tag_size_m) {
  TagPose out;
  if (!(tag_size_m > 0.0)) return out;
  // Rebuild a detection in libapriltag's pixel convention.
  apriltag_detection_t det{};
  // libapriltag.so exports none of the matd_* helpers; a matd_t is a header followed by its
  // row-major data, released with free() (as matd_destroy does).
  matd_t* H = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + 9 * sizeof(double)));
  if (H == nullptr) return out;
  H->nrows = 3;
  H->ncols = 3;
  const Eigen::Matrix3d H_lib = [&] {
    Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
    shift(0, 2) = kLibApriltagPixelOffset;
    shift(1, 2) = kLibApriltagPixelOffset;
    return Eigen::Matrix3d(shift * detection.H);
  }();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) MATD_EL(H, r, c) = H_lib(r, c);
  }
  det.H = H;
  for (int k = 0; k < 4; ++k) {
    det.p[k][0] = detection.corners[k].x() + kLibApriltagPixelOffset;
    det.p[k][1] = detection.corners[k].y() + kLibApriltagPixelOffset;
  }
  det.c[0] = detection.center.x() + kLibApriltagPixelOffset;
  det.c[1] = detection.center.y() + kLibApriltagPixelOffset;
  apriltag_detection_info_t info{&det,
                                 tag_size_m,
                                 cam.fx,
                                 cam.fy,
                                 cam.cx + kLibApriltagPixelOffset,
                                 cam.cy + kLibApriltagPixelOffset};
  apriltag_pose_t pose{nullptr, nullptr};
  estimate_tag_pose(&info, &pose);
  std::free(H);
  if (pose.R == nullptr || pose.t == nullptr) {
    std::free(pose.R);
    std::free(pose.t);
    return out;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.T_C_tag.linear()(r, c) = MATD_EL(pose.R, r, c);
    out.T_C_tag.translation()(r) = MATD_EL(pose.t, r, 0);
  }
  std::free(pose.R);
  std::free(pose.t);
  out.reprojection_rms_px = tagReprojectionRms(cam, detection.corners, tag_size_m, out.T_C_tag);
  out.alternative_rms_px = out.reprojection_rms_px;
  out.valid = out.T_C_tag.matrix().allFinite();
  return out;
}

Eigen::Isometry3d vispTagFrameFromApriltag(const Eigen::Isometry3d& T_C_tag) {
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T_C_tag * flip;
}

}  // namespace samfov
