#include "samfov/perception/target_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "samfov/core/rotation.hpp"
#include "samfov/perception/camera_mount.hpp"

namespace samfov {

const char* toString(TargetStatus status) {
  switch (status) {
    case TargetStatus::kUnknown:
      return "unknown";
    case TargetStatus::kTracking:
      return "tracking";
    case TargetStatus::kLost:
      return "lost";
  }
  return "unknown";
}

const char* toString(FrameResult result) {
  switch (result) {
    case FrameResult::kAccepted:
      return "accepted";
    case FrameResult::kRejectedOutlier:
      return "rejected_outlier";
    case FrameResult::kReinitialised:
      return "reinitialised";
    case FrameResult::kNoMeasurement:
      return "no_measurement";
    case FrameResult::kNoJointState:
      return "no_joint_state";
    case FrameResult::kRejectedInconsistent:
      return "rejected_inconsistent";
    case FrameResult::kRejectedCalibration:
      return "rejected_calibration";
  }
  return "unknown";
}

TargetTracker::TargetTracker(const RobotModel& model, std::vector<CameraModel> cameras,
                             const TargetTrackerOptions& options)
    : model_(model), cameras_(std::move(cameras)), options_(options) {
  for (const CameraModel& cam : cameras_) cameraMountFrame(model_, cam);  // throws if unknown
  box_.resize(cameras_.size());
  hole_.resize(cameras_.size());
  disagreements_.resize(2 * cameras_.size() * cameras_.size());
  broken_.assign(cameras_.size(), false);
}

TargetTracker::TargetTracker(const RobotModel& model, std::vector<CameraModel> cameras,
                             const Scene& scene, TargetTrackerOptions options)
    : TargetTracker(model, std::move(cameras), [&] {
        if (!options.T_O_H) options.T_O_H = scene.T_O_H();
        return options;
      }()) {}

namespace {

double maxEigenvalue(const Eigen::Matrix3d& P) {
  return std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().maxCoeff());
}

}  // namespace

double TargetTracker::systematicVariance(double range_m) const {
  const double t = options_.extrinsic_translation_std_m;
  const double r = range_m * options_.extrinsic_rotation_std_rad;
  return t * t + r * r;
}

bool TargetTracker::holeAgreesWithBox(const Eigen::Isometry3d& T_W_H, int c, double range_m,
                                      bool check_axis, std::int64_t t_ns) const {
  if (!options_.T_O_H) return true;
  // The same camera's box shares its calibration error; another camera's does not.
  TargetEstimate box_now = at(box_[static_cast<std::size_t>(c)].estimate, t_ns);
  double variance = 0.0;
  if (box_now.status == TargetStatus::kTracking) {
    variance = maxEigenvalue(box_now.position_covariance);
  } else {
    box_now = fused(box_, t_ns);
    if (box_now.status != TargetStatus::kTracking) return true;
    variance = maxEigenvalue(box_now.position_covariance) + systematicVariance(range_m);
  }
  const Eigen::Isometry3d T_W_H_box = box_now.T_W * *options_.T_O_H;
  const double gate = options_.hole_box_gate_m + 3.0 * std::sqrt(variance);
  if (!((T_W_H.translation() - T_W_H_box.translation()).norm() <= gate)) return false;
  if (check_axis) {
    const Eigen::Vector3d a = T_W_H.linear().col(2), b = T_W_H_box.linear().col(2);
    if (!(std::atan2(a.cross(b).norm(), a.dot(b)) <= options_.orientation_gate_rad)) return false;
  }
  return true;
}

bool TargetTracker::calibrationBroken(int camera_index) const {
  return camera_index >= 0 && camera_index < static_cast<int>(broken_.size()) &&
         broken_[static_cast<std::size_t>(camera_index)];
}

int TargetTracker::checkCalibration(bool hole, int c, const Eigen::Vector3d& p_W,
                                    const Eigen::Matrix3d& R_W, double range_m, std::int64_t t_ns) {
  if (options_.calibration_frames <= 0) return -1;
  const std::size_t n = cameras_.size();
  for (std::size_t j = 0; j < n; ++j) {
    if (static_cast<int>(j) == c || broken_[j]) continue;
    // Camera j's view of the target now: its own track, or for the hole its box's hole. Only a
    // track in time: a stale one has not seen what may have changed since.
    Eigen::Vector3d p_ref;
    Eigen::Matrix3d P_ref;
    double range_ref = 0.0;
    std::int64_t ref_updated_ns = 0;
    const TargetEstimate own = at((hole ? hole_ : box_)[j].estimate, t_ns);
    if (own.status == TargetStatus::kTracking) {
      p_ref = own.T_W.translation();
      P_ref = own.position_covariance;
      range_ref = (hole ? hole_ : box_)[j].range_m;
      ref_updated_ns = own.last_update_ns;
    } else {
      const TargetEstimate box = at(box_[j].estimate, t_ns);
      if (!hole || !options_.T_O_H || box.status != TargetStatus::kTracking) continue;
      p_ref = (box.T_W * *options_.T_O_H).translation();
      P_ref = box.position_covariance;
      range_ref = box_[j].range_m;
      ref_updated_ns = box.last_update_ns;
    }
    Disagreement& d = disagreements_[((hole ? 1 : 0) * n + static_cast<std::size_t>(c)) * n + j];
    const Eigen::Vector3d offset = p_W - p_ref;
    const double gate = options_.calibration_gate_m +
                        3.0 * std::sqrt(maxEigenvalue(P_ref + R_W) + systematicVariance(range_m) +
                                        systematicVariance(range_ref));
    if (offset.norm() <= gate) {
      // In agreement: where each camera puts the target now (c's own track if it has one).
      const TargetEstimate mine =
          at((hole ? hole_ : box_)[static_cast<std::size_t>(c)].estimate, t_ns);
      d = Disagreement{};
      d.agreed = true;
      d.agreed_ns = t_ns;
      d.p_agreed = mine.status == TargetStatus::kTracking ? mine.T_W.translation() : p_W;
      d.ref_agreed = p_ref;
      continue;
    }
    // The same offset each time (the two cameras are each self-consistent), and recent.
    const double spread = options_.calibration_gate_m + 3.0 * std::sqrt(maxEigenvalue(R_W));
    const bool stale = 1e-9 * static_cast<double>(t_ns - d.last_ns) > options_.lost_timeout_s;
    if (d.frames > 0 && (stale || (p_W - p_ref - d.offsetMean()).norm() > spread)) d.restart();
    if (d.frames == 0) d.first_ns = t_ns;
    ++d.frames;
    d.p_sum += p_W;
    d.ref_sum += p_ref;
    d.last_ns = t_ns;
    // Both cameras must have gone on seeing their own view meanwhile: a target that moved where
    // only camera c sees it now disagrees with j's older track too, and is no calibration fault.
    if (d.frames < options_.calibration_frames || ref_updated_ns < d.first_ns) continue;
    // One calibration broke. Evidence, strongest first: the camera whose view of the static
    // target moved since the two last agreed (a knock moves it in that camera's view only); the
    // camera whose own track jumped (re-initialised after outliers) since; the camera whose
    // systematic error at its range is the larger (the same knock moves its estimate farther).
    const double moved_c = d.agreed ? (d.p_sum / d.frames - d.p_agreed).norm() : 0.0;
    const double moved_j = d.agreed ? (d.ref_sum / d.frames - d.ref_agreed).norm() : 0.0;
    const double moved_min = 0.5 * (d.offsetMean().norm() - gate);  // clearly, not noise
    const auto jumped = [&](std::size_t k) {
      return std::max(box_[k].jumped_ns, hole_[k].jumped_ns) > d.agreed_ns;
    };
    const bool c_jumped = jumped(static_cast<std::size_t>(c)), j_jumped = jumped(j);
    const double ratio =
        std::sqrt(systematicVariance(range_m) / std::max(1e-12, systematicVariance(range_ref)));
    int suspect = -1;
    if (moved_c > std::max(moved_min, 2.0 * moved_j)) {
      suspect = c;
    } else if (moved_j > std::max(moved_min, 2.0 * moved_c)) {
      suspect = static_cast<int>(j);
    } else if (c_jumped != j_jumped) {
      suspect = c_jumped ? c : static_cast<int>(j);
    } else if (ratio >= options_.calibration_suspect_ratio) {
      suspect = c;
    } else if (ratio * options_.calibration_suspect_ratio <= 1.0) {
      suspect = static_cast<int>(j);
    }
    const double disagreement = d.offsetMean().norm();
    d.restart();
    if (suspect < 0) {
      if (!d.reported) {
        calibration_faults_.push_back({-1, c, static_cast<int>(j), hole, disagreement, t_ns});
      }
      d.reported = true;
      continue;
    }
    calibration_faults_.push_back({suspect, c, static_cast<int>(j), hole, disagreement, t_ns});
    broken_[static_cast<std::size_t>(suspect)] = true;
    for (Tracks* tracks : {&box_, &hole_}) {
      TargetEstimate& e = (*tracks)[static_cast<std::size_t>(suspect)].estimate;
      if (e.status != TargetStatus::kUnknown) e.status = TargetStatus::kLost;
    }
    return suspect;
  }
  return -1;
}

void TargetTracker::addJointState(std::int64_t t_ns, const VectorN& q) {
  if (!joints_.empty() && t_ns <= joints_.back().first) return;  // out of order: ignored
  if (!q.allFinite()) return;
  joints_.emplace_back(t_ns, q);
  while (joints_.size() > options_.joint_buffer_size) joints_.pop_front();
}

bool TargetTracker::jointStateAt(std::int64_t t_ns, VectorN* q) const {
  if (joints_.empty() || t_ns < joints_.front().first || t_ns > joints_.back().first) return false;
  const auto upper =
      std::lower_bound(joints_.begin(), joints_.end(), t_ns,
                       [](const auto& sample, std::int64_t t) { return sample.first < t; });
  if (upper->first == t_ns) {
    *q = upper->second;
    return true;
  }
  const auto lower = upper - 1;
  const double gap = 1e-9 * static_cast<double>(upper->first - lower->first);
  if (gap > options_.max_joint_gap_s) return false;
  const double s =
      static_cast<double>(t_ns - lower->first) / static_cast<double>(upper->first - lower->first);
  *q = (1.0 - s) * lower->second + s * upper->second;
  return true;
}

bool TargetTracker::cameraPoseAt(int camera_index, std::int64_t t_ns, Eigen::Isometry3d* T_W_C) {
  if (camera_index < 0 || camera_index >= static_cast<int>(cameras_.size())) return false;
  VectorN q;
  if (!jointStateAt(t_ns, &q)) return false;
  *T_W_C = cameraPoseInWorld(model_, data_, q, cameras_[camera_index]);
  return true;
}

FrameResult TargetTracker::fuse(Tracks& tracks, int c, const Eigen::Isometry3d& T_W_measured,
                                const Eigen::Matrix3d& R_W, double range_m, std::int64_t t_ns,
                                MeasuredOrientation orientation) {
  TargetEstimate& target = tracks[static_cast<std::size_t>(c)].estimate;
  const TargetEstimate now = at(target, t_ns);
  const bool fresh = now.status != TargetStatus::kTracking;
  // A fresh track is compared with the other cameras' estimate, the gate widened by both
  // cameras' systematic error; a running one with itself (its calibration error is common).
  const TargetEstimate others = fresh ? fused(tracks, t_ns, c) : TargetEstimate{};
  const bool gated = !fresh || others.status == TargetStatus::kTracking;
  const TargetEstimate& reference = fresh ? others : target;
  const Eigen::Vector3d z_estimate = reference.T_W.linear().col(2);
  const Eigen::Vector3d z_measured = T_W_measured.linear().col(2);
  // A restart after outliers (the target moved) also restarts the counts behind the confidence.
  auto restart = [&](FrameResult result) {
    const bool moved = result == FrameResult::kReinitialised;
    const int accepted = moved ? 0 : target.accepted, rejected = moved ? 0 : target.rejected;
    const int rejected_inconsistent = target.rejected_inconsistent;
    target = TargetEstimate{};
    target.accepted = accepted + 1;
    target.rejected = rejected;
    target.rejected_inconsistent = rejected_inconsistent;
    target.T_W = T_W_measured;
    target.position_covariance = R_W;
    target.status = TargetStatus::kTracking;
    target.last_update_ns = t_ns;
    tracks[static_cast<std::size_t>(c)].range_m = range_m;
    return result;
  };
  if (gated) {
    const double dp = (T_W_measured.translation() - reference.T_W.translation()).norm();
    double dr = 0.0;
    if (orientation == MeasuredOrientation::kFull) {
      dr = rotationAngle(reference.T_W.linear().transpose() * T_W_measured.linear());
    } else if (orientation == MeasuredOrientation::kAxis) {
      dr = std::atan2(z_estimate.cross(z_measured).norm(), z_estimate.dot(z_measured));
    }
    const double widen = fresh ? 3.0 * std::sqrt(maxEigenvalue(others.position_covariance) +
                                                 systematicVariance(range_m))
                               : 0.0;
    if (dp > options_.position_gate_m + widen || dr > options_.orientation_gate_rad) {
      ++target.rejected;
      ++target.consecutive_outliers;
      if (target.consecutive_outliers < options_.reinit_after_outliers)
        return FrameResult::kRejectedOutlier;
      // The target itself moved: restart from this measurement, and drop the other cameras'
      // tracks that disagree with it.
      restart(FrameResult::kReinitialised);
      // A running track that jumps: this camera's view changed (the target, or its calibration).
      if (!fresh) tracks[static_cast<std::size_t>(c)].jumped_ns = t_ns;
      for (std::size_t j = 0; j < tracks.size(); ++j) {
        if (static_cast<int>(j) == c) continue;
        TargetEstimate& other = tracks[j].estimate;
        if (at(other, t_ns).status != TargetStatus::kTracking) continue;
        const double gate =
            options_.position_gate_m +
            3.0 * std::sqrt(maxEigenvalue(other.position_covariance + R_W) +
                            systematicVariance(range_m) + systematicVariance(tracks[j].range_m));
        if ((other.T_W.translation() - T_W_measured.translation()).norm() > gate) {
          other.status = TargetStatus::kLost;
        }
      }
      return FrameResult::kReinitialised;
    }
  }
  target.consecutive_outliers = 0;
  if (fresh) return restart(FrameResult::kAccepted);
  // Kalman update of a random-walk position; the same scalar gain blends the orientation.
  const double dt = std::max(0.0, 1e-9 * static_cast<double>(t_ns - target.last_update_ns));
  const Eigen::Matrix3d P = target.position_covariance +
                            Eigen::Matrix3d::Identity() * options_.process_noise_m2_per_s * dt;
  const Eigen::Matrix3d K = P * (P + R_W).inverse();
  target.T_W.translation() += K * (T_W_measured.translation() - target.T_W.translation());
  target.position_covariance = (Eigen::Matrix3d::Identity() - K) * P;
  const double gain = std::clamp(K.trace() / 3.0, 0.0, 1.0);
  const Eigen::Quaterniond q_est(target.T_W.linear());
  if (orientation == MeasuredOrientation::kFull) {
    const Eigen::Quaterniond q_meas =
        alignedQuaternion(Eigen::Quaterniond(T_W_measured.linear()), q_est);
    target.T_W.linear() = q_est.slerp(gain, q_meas).normalized().toRotationMatrix();
  } else if (orientation == MeasuredOrientation::kAxis) {
    // The same fraction of the smallest rotation that takes the estimated axis to the
    // measured one: the axis is filtered, the arbitrary x axis stays where it was.
    const Eigen::Quaterniond to_measured =
        Eigen::Quaterniond::FromTwoVectors(z_estimate, z_measured);
    const Eigen::Quaterniond step = Eigen::Quaterniond::Identity().slerp(gain, to_measured);
    target.T_W.linear() = (step * q_est).normalized().toRotationMatrix();
  }
  Track& track = tracks[static_cast<std::size_t>(c)];
  track.range_m += gain * (range_m - track.range_m);  // the range the estimate averages
  target.status = TargetStatus::kTracking;
  target.last_update_ns = std::max(target.last_update_ns, t_ns);
  ++target.accepted;
  return FrameResult::kAccepted;
}

std::pair<FrameResult, FrameResult> TargetTracker::addFrame(const CameraFrame& frame) {
  Eigen::Isometry3d T_W_C;
  if (!cameraPoseAt(frame.camera_index, frame.exposure_ns, &T_W_C)) {
    return {FrameResult::kNoJointState, FrameResult::kNoJointState};
  }
  const int c = frame.camera_index;
  if (broken_[static_cast<std::size_t>(c)]) {
    return {FrameResult::kRejectedCalibration, FrameResult::kRejectedCalibration};
  }
  const double floor2 = options_.min_measurement_std_m * options_.min_measurement_std_m;
  FrameResult box_result = FrameResult::kNoMeasurement;
  if (frame.box.ok()) {
    const Eigen::Isometry3d T_W_O = T_W_C * frame.box.T_C_O;
    // The translation covariance of T_C_O in C, carried to W; floored.
    Eigen::Matrix3d R = T_W_C.linear() * frame.box.covariance.bottomRightCorner<3, 3>() *
                        T_W_C.linear().transpose();
    if (!R.allFinite() || R.trace() <= 0.0)
      R = Eigen::Matrix3d::Identity() * options_.default_measurement_std_m *
          options_.default_measurement_std_m;
    R += Eigen::Matrix3d::Identity() * floor2;
    const double range = frame.box.T_C_O.translation().norm();
    if (checkCalibration(false, c, T_W_O.translation(), R, range, frame.exposure_ns) == c) {
      return {FrameResult::kRejectedCalibration, FrameResult::kRejectedCalibration};
    }
    box_result = fuse(box_, c, T_W_O, R, range, frame.exposure_ns, MeasuredOrientation::kFull);
  }
  // A hole track that disagrees with the tracked box is dropped (the box is the better evidence).
  for (std::size_t j = 0; j < hole_.size(); ++j) {
    TargetEstimate& h = hole_[j].estimate;
    if (h.status == TargetStatus::kTracking &&
        !holeAgreesWithBox(h.T_W, static_cast<int>(j), hole_[j].range_m, false,
                           frame.exposure_ns)) {
      h.status = TargetStatus::kLost;
    }
  }
  FrameResult hole_result = FrameResult::kNoMeasurement;
  if (frame.hole.found) {
    Eigen::Isometry3d T_C_H = Eigen::Isometry3d::Identity();
    T_C_H.translation() = frame.hole.center_C;
    // A frame whose z is the hole axis (the axis is what matters; x is arbitrary but stable).
    const Eigen::Vector3d z = frame.hole.axis_C.normalized();
    const Eigen::Vector3d helper =
        std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d x = (helper - helper.dot(z) * z).normalized();
    T_C_H.linear().col(0) = x;
    T_C_H.linear().col(1) = z.cross(x);
    T_C_H.linear().col(2) = z;
    const double std_m = frame.hole.method == HoleMethod::kDirect
                             ? 4.0 * options_.default_measurement_std_m
                             : options_.default_measurement_std_m;
    const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * (std_m * std_m + floor2);
    // An ambiguous axis (direct method, two-fold) is neither gated on nor fused.
    const MeasuredOrientation axis =
        frame.hole.axis_ambiguous ? MeasuredOrientation::kNone : MeasuredOrientation::kAxis;
    const Eigen::Isometry3d T_W_H = T_W_C * T_C_H;
    const double range = frame.hole.center_C.norm();
    if (checkCalibration(true, c, T_W_H.translation(), R, range, frame.exposure_ns) == c) {
      return {box_result, FrameResult::kRejectedCalibration};
    }
    if (!holeAgreesWithBox(T_W_H, c, range, axis == MeasuredOrientation::kAxis,
                           frame.exposure_ns)) {
      ++hole_[static_cast<std::size_t>(c)].estimate.rejected_inconsistent;
      hole_result = FrameResult::kRejectedInconsistent;
    } else {
      hole_result = fuse(hole_, c, T_W_H, R, range, frame.exposure_ns, axis);
    }
  }
  return {box_result, hole_result};
}

TargetEstimate TargetTracker::at(const TargetEstimate& target, std::int64_t now_ns) const {
  TargetEstimate out = target;
  if (target.status == TargetStatus::kUnknown) return out;
  if (target.status == TargetStatus::kLost) {  // dropped (inconsistent)
    out.confidence = 0.0;
    return out;
  }
  const double age = 1e-9 * static_cast<double>(now_ns - target.last_update_ns);
  if (age > options_.lost_timeout_s) {
    out.status = TargetStatus::kLost;
    out.confidence = 0.0;
    return out;
  }
  // Confidence grows with the accepted measurements, shrinks with outliers and age.
  const double support = 1.0 - std::exp(-static_cast<double>(target.accepted) / 3.0);
  const double outlier_penalty = 1.0 / (1.0 + target.consecutive_outliers);
  out.confidence = support * outlier_penalty *
                   std::exp(-std::max(0.0, age) / options_.confidence_time_constant_s);
  return out;
}

TargetEstimate TargetTracker::fused(const Tracks& tracks, std::int64_t now_ns, int exclude) const {
  // Every track that was not dropped counts, a timed-out one too (its camera stopped seeing a
  // target that does not move: cam1 once the peg hides the mouth), its covariance grown by the
  // random walk over its age; the target is tracked while at least one track is in time.
  TargetEstimate out;
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  Eigen::Vector3d information_p = Eigen::Vector3d::Zero();
  double best_trace = std::numeric_limits<double>::infinity();
  bool any_included = false, any_lost = false;
  for (std::size_t j = 0; j < tracks.size(); ++j) {
    if (static_cast<int>(j) == exclude) continue;
    const TargetEstimate& raw = tracks[j].estimate;
    const TargetEstimate e = at(raw, now_ns);
    out.accepted += e.accepted;
    out.rejected += e.rejected;
    out.rejected_inconsistent += e.rejected_inconsistent;
    out.consecutive_outliers = std::max(out.consecutive_outliers, e.consecutive_outliers);
    if (raw.status == TargetStatus::kUnknown) continue;
    if (e.status != TargetStatus::kTracking) any_lost = true;
    if (raw.status != TargetStatus::kTracking) continue;  // dropped
    const double age = std::max(0.0, 1e-9 * static_cast<double>(now_ns - raw.last_update_ns));
    const Eigen::Matrix3d C = raw.position_covariance +
                              Eigen::Matrix3d::Identity() * (options_.process_noise_m2_per_s * age +
                                                             systematicVariance(tracks[j].range_m));
    const Eigen::Matrix3d C_inv = C.inverse();
    information += C_inv;
    information_p += C_inv * raw.T_W.translation();
    if (C.trace() < best_trace) {
      best_trace = C.trace();
      out.T_W.linear() = raw.T_W.linear();
    }
    any_included = true;
    out.last_update_ns = std::max(out.last_update_ns, raw.last_update_ns);
    if (e.status == TargetStatus::kTracking) {
      out.status = TargetStatus::kTracking;
      out.confidence = std::max(out.confidence, e.confidence);
    }
  }
  if (any_included) {
    out.position_covariance = information.inverse();
    out.T_W.translation() = out.position_covariance * information_p;
  }
  if (out.status != TargetStatus::kTracking && any_lost) {
    out.status = TargetStatus::kLost;
    out.confidence = 0.0;
  }
  return out;
}

TargetEstimate TargetTracker::box(std::int64_t now_ns) const { return fused(box_, now_ns); }
TargetEstimate TargetTracker::hole(std::int64_t now_ns) const { return fused(hole_, now_ns); }

TargetEstimate TargetTracker::box(std::int64_t now_ns, int camera_index) const {
  if (camera_index < 0 || camera_index >= static_cast<int>(box_.size())) return {};
  return at(box_[static_cast<std::size_t>(camera_index)].estimate, now_ns);
}

TargetEstimate TargetTracker::hole(std::int64_t now_ns, int camera_index) const {
  if (camera_index < 0 || camera_index >= static_cast<int>(hole_.size())) return {};
  return at(hole_[static_cast<std::size_t>(camera_index)].estimate, now_ns);
}

}  // namespace samfov
