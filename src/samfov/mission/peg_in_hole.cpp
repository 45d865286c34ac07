#include "samfov/mission/peg_in_hole.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "samfov/core/rotation.hpp"

namespace samfov::mission {
namespace {

constexpr double kDt = 1e-3;  // update() is called once per control period

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

bool tracking(const TargetEstimate& e) { return e.status == TargetStatus::kTracking; }

/// The smallest rotation taking unit vector a onto unit vector b.
Eigen::Matrix3d rotationBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

// Depths and offsets below, in the hole frame of the estimate.
constexpr double kEnteredDepthM = 0.006;  // the peg is inside the mouth beyond this
constexpr double kLandedHoldS = 0.3;      // force at the limit this long: landed, search
constexpr double kProbeTimeoutS = 3.0;    // a probe that neither stalls nor enters: next one
constexpr double kVerifyHoldS = 0.5;
constexpr double kViewTimeoutS = 20.0;  // fov_adjust: the hole must be seen within this
// align: a hole estimate this far from the one the tool is above is a new one (a camera's
// calibration was found broken); healthy cameras refine cam0's estimate by a few mm.
constexpr double kReapproachM = 0.020;

/// The probe points of the rim search, in the hole frame's xy: rings every `pitch` out to
/// `radius`, each with points at most `pitch` apart (the centre, where the peg landed, is not
/// probed again). The peg enters when within its radial clearance of the axis, so a pitch below
/// the clearance times sqrt(2) leaves no gap.
std::vector<Eigen::Vector2d> probePoints(double radius, double pitch) {
  std::vector<Eigen::Vector2d> points;
  for (int ring = 1; ring * pitch <= radius + 1e-12; ++ring) {
    const double r = ring * pitch;
    const int n = std::max(6, static_cast<int>(std::ceil(2.0 * M_PI * r / pitch)));
    const double phase = (ring % 2) * M_PI / n;  // rings staggered
    for (int i = 0; i < n; ++i) {
      const double a = phase + 2.0 * M_PI * i / n;
      points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  return points;
}

}  // namespace

const char* toString(MissionState state) {
  switch (state) {
    case MissionState::kSearch:
      return "search";
    case MissionState::kObserve:
      return "observe";
    case MissionState::kFovAdjust:
      return "fov_adjust";
    case MissionState::kApproach:
      return "approach";
    case MissionState::kAlign:
      return "align";
    case MissionState::kInsert:
      return "insert";
    case MissionState::kVerify:
      return "verify";
    case MissionState::kRetract:
      return "retract";
    case MissionState::kDone:
      return "done";
    case MissionState::kFailed:
      return "failed";
  }
  return "unknown";
}

PegInHoleTask::PegInHoleTask(const MissionSpec& spec, double K_axial_N_m, double hole_depth_m,
                             double hole_diameter_m, const Eigen::Isometry3d& T_W_E0)
    : spec_(spec),
      K_axial_(K_axial_N_m),
      hole_depth_(hole_depth_m),
      hole_radius_(0.5 * hole_diameter_m),
      path_(T_W_E0),
      T_W_Ed_(T_W_E0),
      T_W_E_(T_W_E0) {
  std::fill(std::begin(entered_at_), std::end(entered_at_), -1.0);
  entered_at_[static_cast<int>(MissionState::kSearch)] = 0.0;
}

void PegInHoleTask::enter(MissionState next, double t, const std::string& reason) {
  events_.push_back({t, state_, next, reason});
  state_ = next;
  state_start_ = t;
  double& first = entered_at_[static_cast<int>(next)];
  if (first < 0.0) first = t;
}

void PegInHoleTask::fail(double t, const std::string& reason) {
  holdHere(t);
  failure_reason_ = reason;
  enter(MissionState::kFailed, t, reason);
}

Eigen::Isometry3d PegInHoleTask::poseAboveHole(double height,
                                               const Eigen::Vector2d& offset_H) const {
  const Eigen::Vector3d z_H = T_W_H_.linear().col(2);
  const Eigen::Matrix3d& R_now = T_W_Ed_.linear();
  const Eigen::Matrix3d R = rotationBetween(R_now.col(2), -z_H) * R_now;
  const Eigen::Vector3d p = T_W_H_.translation() + height * z_H +
                            T_W_H_.linear() * Eigen::Vector3d(offset_H.x(), offset_H.y(), 0.0);
  return makePose(R, p);
}

void PegInHoleTask::moveTo(const Eigen::Isometry3d& target, double speed, double t) {
  const double distance = (target.translation() - T_W_Ed_.translation()).norm();
  const double angle = Eigen::AngleAxisd(T_W_Ed_.linear().transpose() * target.linear()).angle();
  // A minimum-jerk move peaks at 1.875 times its mean speed.
  const double duration = std::max({0.5, 1.875 * distance / speed, 1.875 * angle / 0.5});
  path_ = EeTrajectory(T_W_Ed_);
  path_.plan(target, t, duration);
  move_end_s_ = t + duration;
}

Eigen::Isometry3d PegInHoleTask::holeFrame(const MissionInputs& in) const {
  Eigen::Isometry3d T = in.hole.T_W;
  // The hole's axis is the top face's normal: the tags' pose gives it far better than the
  // mouth ellipse's shape does (a few degrees of tilt wedge a peg with 2.5 mm of clearance).
  if (in.box.status == TargetStatus::kTracking) {
    const Eigen::Vector3d z_box = in.box.T_W.linear().col(2);
    T.linear() = rotationBetween(T.linear().col(2), z_box) * T.linear();
  }
  return T;
}

void PegInHoleTask::holdHere(double t) {
  path_ = EeTrajectory(T_W_Ed_);
  move_end_s_ = t;
}

void PegInHoleTask::update(const MissionInputs& in, TaskReferences& refs) {
  const double t = in.t;
  T_W_E_ = in.T_W_E;
  const InsertionSpec& ins = spec_.insertion;
  // Believed depth of the tip below the mouth of the hole estimate in use.
  const Eigen::Vector3d z_H = T_W_H_.linear().col(2);
  const Eigen::Vector3d d_W = T_W_E_.translation() - T_W_H_.translation();
  depth_ = -d_W.dot(z_H);
  const Eigen::Vector3d lateral_W = d_W - d_W.dot(z_H) * z_H;

  if (!finished() && t >= spec_.timeout_s) {
    if (succeeded_) {  // verified, retracting: the insertion stands, the tool is held here
      holdHere(t);
      enter(MissionState::kDone, t,
            fmt("global timeout (%.0f s) during retract; the insertion was verified: holding",
                spec_.timeout_s));
    } else {
      fail(t, fmt("global timeout: %.0f s without completing the mission", spec_.timeout_s));
    }
  }
  bool direct_reference = false;  // insert/verify write the reference themselves

  switch (state_) {
    case MissionState::kSearch:
      if (tracking(in.box) || tracking(in.hole)) {
        enter(MissionState::kObserve, t,
              tracking(in.box) ? fmt("box tracked (%.0f measurements accepted)", in.box.accepted)
                               : std::string("hole tracked"));
      }
      break;

    case MissionState::kObserve:
      if (!tracking(in.box) && !tracking(in.hole)) {
        enter(MissionState::kSearch, t, "box lost before the view was optimised");
      } else if (t - state_start_ >= spec_.observe_s) {
        enter(
            MissionState::kFovAdjust, t,
            fmt("box tracked for %.1f s (confidence %.2f); ", t - state_start_, in.box.confidence) +
                (spec_.fov.enabled ? "optimising the view" : "FoV optimizer off: yaw held"));
      }
      break;

    case MissionState::kFovAdjust:
      if (tracking(in.hole) && in.hole.accepted >= 3 && in.yaw_settled && in.fov_planned) {
        T_W_H_ = holeFrame(in);
        moveTo(poseAboveHole(ins.approach_height_m, Eigen::Vector2d::Zero()),
               ins.approach_speed_m_s, t);
        enter(MissionState::kApproach, t,
              fmt("hole tracked by cam0 (%.0f measurements, confidence %.2f), yaw settled",
                  in.hole.accepted, in.hole.confidence));
      } else if (t - state_start_ > kViewTimeoutS) {
        fail(t, fmt("the hole was not seen within %.0f s ", kViewTimeoutS) +
                    (spec_.fov.enabled ? "of optimising the view" : "with the yaw held") +
                    " (box " + (tracking(in.box) ? "tracked" : "not tracked") + ")");
      }
      break;

    case MissionState::kApproach:
    case MissionState::kAlign: {
      // Until the final descent the hole must stay tracked; after it the estimate is frozen
      // (the peg itself hides the mouth from cam1 there).
      const bool frozen = state_ == MissionState::kAlign && descended_;
      // Backing off after a failed attempt, the peg still hides the mouth from cam1: the move
      // goes on, and the hole must be seen again only once it is done.
      if (backing_off_ && moveDone(t)) backing_off_ = false;
      if (!frozen && !backing_off_ && !tracking(in.hole)) {
        if (lost_since_ < 0.0) {
          lost_since_ = t;
          holdHere(t);
          events_.push_back(
              {t, state_, state_, "hole lost: holding the tool, re-optimising the view"});
        } else if (t - lost_since_ > spec_.lost_timeout_s) {
          fail(t, fmt("hole lost for %.1f s in ", t - lost_since_) + toString(state_));
        }
        break;
      }
      if (lost_since_ >= 0.0) {
        events_.push_back(
            {t, state_, state_, fmt("hole re-acquired after %.1f s; resuming", t - lost_since_)});
        lost_since_ = -1.0;
        T_W_H_ = holeFrame(in);
        moveTo(poseAboveHole(ins.approach_height_m, Eigen::Vector2d::Zero()),
               ins.approach_speed_m_s, t);
        align_confirmed_since_ = -1.0;
        break;
      }
      if (!moveDone(t)) break;
      if (state_ == MissionState::kApproach) {
        T_W_H_ = holeFrame(in);
        moveTo(poseAboveHole(ins.approach_height_m, Eigen::Vector2d::Zero()),
               0.5 * ins.approach_speed_m_s, t);
        cam1_updates_at_align_ = in.cam1_hole_updates;
        align_confirmed_since_ = -1.0;
        descended_ = false;
        enter(MissionState::kAlign, t,
              fmt("above the hole (%.0f mm): cam1 refines the estimate",
                  ins.approach_height_m * 1e3));
        break;
      }
      if (!descended_) {
        // The estimate moved far from the one the tool is above: move above the new one, where
        // cam1 confirms it from straight above, before descending.
        const Eigen::Isometry3d T_W_H_now = holeFrame(in);
        const double moved = (T_W_H_now.translation() - T_W_H_.translation()).norm();
        if (moved > kReapproachM) {
          T_W_H_ = T_W_H_now;
          moveTo(poseAboveHole(ins.approach_height_m, Eigen::Vector2d::Zero()),
                 0.5 * ins.approach_speed_m_s, t);
          cam1_updates_at_align_ = in.cam1_hole_updates;
          align_confirmed_since_ = -1.0;
          events_.push_back({t, state_, state_,
                             fmt("the hole estimate moved %.1f mm: moving above it for cam1 to "
                                 "confirm",
                                 moved * 1e3)});
          break;
        }
        // cam1, straight above the mouth, refines the estimate; then the final descent.
        if (align_confirmed_since_ < 0.0) align_confirmed_since_ = t;
        cam1_confirmed_ = in.cam1_hole_updates >= cam1_updates_at_align_ + 5;
        const bool cam1_timeout = t - align_confirmed_since_ > 2.0 * spec_.lost_timeout_s;
        if ((!cam1_confirmed_ && !cam1_timeout) ||
            t - align_confirmed_since_ < ins.align_settle_s) {
          break;
        }
        T_W_H_ = holeFrame(in);
        moveTo(poseAboveHole(ins.align_height_m, Eigen::Vector2d::Zero()),
               0.5 * ins.approach_speed_m_s, t);
        descended_ = true;
        events_.push_back({t, state_, state_,
                           (cam1_confirmed_ ? std::string("cam1 confirmed the hole")
                                            : std::string("cam1 did not confirm the hole: "
                                                          "cam0's estimate")) +
                               fmt("; descending to %.0f mm", ins.align_height_m * 1e3)});
        break;
      }
      const Eigen::Vector3d z = T_W_H_.linear().col(2);
      const Eigen::Vector3d e = T_W_E_.translation() - T_W_H_.translation();
      const double lateral = (e - e.dot(z) * z).norm();
      ref_depth_ = -ins.align_height_m;
      best_depth_ = depth_;
      progress_at_ = t;
      landed_ = false;
      search_active_ = false;
      lateral_offset_.setZero();
      enter(MissionState::kInsert, t, fmt("tip %.2f mm from the hole axis", lateral * 1e3));
      break;
    }

    case MissionState::kInsert: {
      direct_reference = true;
      const double force_lead = ins.max_force_N / K_axial_;
      const double target_depth = hole_depth_ + 0.003;  // push lightly on the bottom
      const double lifted = landed_depth_ - ins.search_lift_m;
      if (search_active_ && probe_phase_ != ProbePhase::kDescend) {
        // Between probes the peg is lifted off the surface: moving it while it presses would
        // only drag it (friction held the tip while a dragged spiral swept its reference).
        ref_depth_ = std::max(ref_depth_ - ins.insert_speed_m_s * kDt, lifted);
      } else {
        // A probe descends at twice the insertion rate: it has only the lift to cover before
        // it stalls or sinks.
        const double rate = (search_active_ ? 2.0 : 1.0) * ins.insert_speed_m_s;
        ref_depth_ = std::min({ref_depth_ + rate * kDt, depth_ + force_lead, target_depth});
      }
      axial_force_ = K_axial_ * std::max(0.0, ref_depth_ - depth_);
      const bool at_limit = ref_depth_ - depth_ > 0.8 * ins.max_force_N / K_axial_;
      if (depth_ > best_depth_ + 0.001) {
        best_depth_ = depth_;
        progress_at_ = t;
      }
      // Deep enough, and at the bottom (or pushing at the force limit there).
      if (depth_ >= ins.depth_fraction * hole_depth_ &&
          (at_limit || ref_depth_ >= target_depth - 1e-9)) {
        enter(MissionState::kVerify, t,
              fmt("believed depth %.1f mm of %.1f mm, axial force %.1f N", depth_ * 1e3,
                  hole_depth_ * 1e3, axial_force_));
        break;
      }
      // The believed depth carries the estimate's error along the axis (millimetres), so a
      // landing is judged from the motion: stalled at the force limit, not yet half-way down.
      // The peg is in the mouth once it is kEnteredDepthM below where it landed; there the
      // walls guide it, and the lateral reference follows the tip.
      const Eigen::Vector3d lat_H = T_W_H_.linear().transpose() * lateral_W;
      const double entered_below = landed_ ? landed_depth_ + kEnteredDepthM : kEnteredDepthM;
      if (depth_ > entered_below) {
        if (search_active_) {
          events_.push_back({t, state_, state_,
                             fmt("the peg entered the hole at probe %.0f, %.1f mm from the "
                                 "estimate",
                                 static_cast<double>(probe_ + 1), lateral_offset_.norm() * 1e3)});
          search_active_ = false;
        }
        lateral_offset_ = lat_H.head<2>();
      } else if (!search_active_ && at_limit && t - progress_at_ > kLandedHoldS &&
                 depth_ < 0.5 * hole_depth_ && ins.search_radius_m > 0.0) {
        search_active_ = true;
        landed_ = true;
        landed_depth_ = depth_;
        probes_ = probePoints(ins.search_radius_m, ins.search_pitch_m);
        probe_ = 0;
        probe_phase_ = ProbePhase::kLift;
        probe_phase_start_ = t;
        ref_depth_ = std::min(ref_depth_, depth_);  // release the push at once
        events_.push_back({t, state_, state_,
                           fmt("landed on the rim at believed depth %.1f mm: probing %.0f points",
                               depth_ * 1e3, static_cast<double>(probes_.size()))});
      }
      std::string jam;
      if (search_active_) {
        // Probe by probe: lift, move to the next point, descend until the peg stalls on the
        // surface (a miss: the next point) or sinks into the mouth (entered, above).
        switch (probe_phase_) {
          case ProbePhase::kLift:
            if (depth_ < landed_depth_ - 0.5 * ins.search_lift_m || t - probe_phase_start_ > 1.0) {
              probe_phase_ = ProbePhase::kMove;
              probe_phase_start_ = t;
            }
            break;
          case ProbePhase::kMove: {
            const Eigen::Vector2d d = probes_[probe_] - lateral_offset_;
            const double step = ins.search_speed_m_s * kDt;
            if (d.norm() <= step) {
              lateral_offset_ = probes_[probe_];
              probe_phase_ = ProbePhase::kDescend;
              probe_phase_start_ = t;
              probe_best_ = depth_;
              probe_progress_at_ = t;
            } else {
              lateral_offset_ += step * d.normalized();
            }
            break;
          }
          case ProbePhase::kDescend:
            if (depth_ > probe_best_ + 0.0002) {
              probe_best_ = depth_;
              probe_progress_at_ = t;
            }
            if ((at_limit && t - probe_progress_at_ > kLandedHoldS) ||
                t - probe_phase_start_ > kProbeTimeoutS) {
              if (++probe_ >= probes_.size()) {
                jam = fmt("probing exhausted: %.0f points up to %.1f mm without entering",
                          static_cast<double>(probes_.size()), ins.search_radius_m * 1e3);
              } else {
                probe_phase_ = ProbePhase::kLift;
                probe_phase_start_ = t;
                ref_depth_ = std::min(ref_depth_, depth_);  // release the push at once
              }
            }
            break;
        }
        progress_at_ = t;
      } else if (t - progress_at_ > ins.jam_timeout_s) {
        jam = fmt("jam: no depth progress for %.1f s at %.1f mm", t - progress_at_, depth_ * 1e3);
      }
      if (!jam.empty()) {
        ++retries_;
        if (retries_ > ins.max_retries) {
          fail(t, jam + fmt(" (%.0f retries used)", ins.max_retries));
          direct_reference = false;
          break;
        }
        search_active_ = false;
        // Back off to above the hole, where cam1 re-estimates it.
        moveTo(poseAboveHole(ins.approach_height_m, Eigen::Vector2d::Zero()),
               0.5 * ins.approach_speed_m_s, t);
        backing_off_ = true;
        cam1_updates_at_align_ = in.cam1_hole_updates;
        align_confirmed_since_ = -1.0;
        descended_ = false;
        enter(MissionState::kAlign, t,
              jam + fmt("; backing off and re-estimating (retry %.0f of %.0f)", retries_,
                        ins.max_retries));
        direct_reference = false;
        break;
      }
      T_W_Ed_ = poseAboveHole(-ref_depth_, lateral_offset_);
      break;
    }

    case MissionState::kVerify:
      direct_reference = true;
      axial_force_ = K_axial_ * std::max(0.0, ref_depth_ - depth_);
      if (depth_ < ins.depth_fraction * hole_depth_ - 0.003) {
        enter(MissionState::kInsert, t, fmt("depth fell to %.1f mm", depth_ * 1e3));
        progress_at_ = t;
      } else if (t - state_start_ >= kVerifyHoldS) {
        // Deep in the hole, the believed tip must lie inside the mouth's circle.
        const double lateral = lateral_W.norm();
        if (lateral > hole_radius_) {
          fail(t, fmt("verify: depth %.1f mm but the tip is %.1f mm off the hole axis",
                      depth_ * 1e3, lateral * 1e3));
          break;
        }
        succeeded_ = true;
        ref_depth_ = depth_;
        T_W_Ed_ = poseAboveHole(-ref_depth_, lateral_offset_);
        moveTo(poseAboveHole(ins.retract_height_m, lateral_offset_), ins.approach_speed_m_s, t);
        enter(MissionState::kRetract, t,
              fmt("inserted: depth %.1f mm (%.0f %% of the hole), held %.1f s", depth_ * 1e3,
                  100.0 * depth_ / hole_depth_, t - state_start_));
        direct_reference = false;
      }
      if (direct_reference) T_W_Ed_ = poseAboveHole(-ref_depth_, lateral_offset_);
      break;

    case MissionState::kRetract:
      axial_force_ = 0.0;
      if (moveDone(t)) enter(MissionState::kDone, t, "retracted; mission complete");
      break;

    case MissionState::kDone:
    case MissionState::kFailed:
      break;
  }

  if (direct_reference) {
    refs.T_W_Ed = T_W_Ed_;
    refs.V_d.setZero();
    refs.Vdot_d.setZero();
  } else {
    path_.evaluate(t, refs);
    T_W_Ed_ = refs.T_W_Ed;
  }
  // In contact (the observer must not learn the contact force away) from the mouth down.
  refs.contact = state_ == MissionState::kInsert || state_ == MissionState::kVerify ||
                 (state_ == MissionState::kRetract && depth_ > -0.005) ||
                 (state_ == MissionState::kFailed && depth_ > -0.005);
}

}  // namespace samfov::mission
