#pragma once
/// @file
/// An autonomous peg-in-hole mission (`samfov run MISSION.yaml`): the robot and its truth (the
/// keys it shares with a scenario), the scene, the cameras as simulated sensors, the FoV
/// optimizer, the calibration error the estimator does not know, and the insertion. Every key
/// has a documented default (datasets/missions/README.md); an unknown key is an error naming it.

#include <cstdint>
#include <string>

#include "samfov/mission/camera_faults.hpp"
#include "samfov/mission/scenario.hpp"

namespace samfov::mission {

/// A camera as a simulated sensor: rendered from the true state at mid-exposure, delivered to
/// perception `latency_s` later.
struct CameraSensorSpec {
  std::string calibration_path;  // the true camera (calib/cam0.yaml, calib/cam1.yaml)
  double exposure_s = 0.004;     // exposure time: motion blur of the image motion during it
  double latency_s = 0.030;      // mid-exposure to delivery
  double noise_std = 2.0;        // Gaussian sensor noise, grey levels
  int supersample = 1;           // renderer supersampling (1: the renderer's loop mode)
};

/// Extrinsic error of the cameras that the estimator does not know: each camera's T_mount_C
/// believed by perception is the true one times a rotation of `rotation_deg` about a random axis
/// and a translation of `translation_m` along a random direction (drawn from the mission seed).
struct CalibrationErrorSpec {
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};

struct FovSpec {
  bool enabled = true;      // false: the yaw is held (the paper's baseline)
  double rate_hz = 10.0;    // re-planning rate
  std::string config_path;  // FoV config (models/fov/default.yaml when empty)
};

/// The insertion, in the hole frame H (z out of the box) of the tracker's estimate.
struct InsertionSpec {
  double approach_height_m = 0.08;  // tool tip above the mouth in `approach`
  double align_height_m = 0.015;    // ... in `align`, where cam1 refines the hole
  double approach_speed_m_s = 0.06;
  double insert_speed_m_s = 0.01;  // descent rate of the reference during `insert`
  double max_force_N = 12.0;       // axial force limit (from the impedance: K_P times offset)
  double depth_fraction = 0.9;     // `verify` needs this fraction of the hole's depth
  double align_settle_s = 0.5;     // cam1 must confirm the hole this long in `align`
  /// The rim search (a landing on the rim): probes on rings every search_pitch_m out to
  /// search_radius_m, each at most search_pitch_m from the next; between probes the peg is
  /// lifted search_lift_m off the surface and moved at search_speed_m_s.
  double search_radius_m = 0.004;
  double search_pitch_m = 0.002;
  double search_speed_m_s = 0.01;
  double search_lift_m = 0.0015;
  double jam_timeout_s = 6.0;      // no depth progress for this long in `insert`: a jam
  int max_retries = 3;             // jams retried (back off, re-estimate) before giving up
  double retract_height_m = 0.08;  // tip above the mouth after `verify`
};

struct MissionSpec {
  std::string source_file;
  std::string description;
  std::string scene_path;  // resolved; models/scene.yaml when not given
  /// The robot and its truth: mode, controller, initial_q_deg, admittance, gains, model_error,
  /// noise, sim, urdf, log_decimation, as a scenario has them (datasets/scenarios/README.md).
  Scenario robot;
  CameraSensorSpec cam0;
  CameraSensorSpec cam1;
  double camera_rate_hz = 30.0;
  CalibrationErrorSpec calibration_error;
  FovSpec fov;
  InsertionSpec insertion;
  double timeout_s = 90.0;      // global: hold and report failure after this (sim time)
  double lost_timeout_s = 4.0;  // target lost this long in a state that needs it: give up
  double observe_s = 0.5;       // the box tracked this long before the view is optimised
  std::uint64_t seed = 1;       // seeds the noise, the model error, the calibration error
  /// Faults of the camera frames (camera_faults.hpp); the robot's own are robot.faults.
  std::vector<CameraFault> camera_faults;
  bool video = true;    // write run.mp4
  int video_every = 2;  // one video frame every this many camera frames
};

/// Parses a mission from YAML (keys in datasets/missions/README.md). Paths are resolved against
/// the file's folder. Throws samfov::Error naming the file and the field.
MissionSpec parseMission(const yaml::Node& root);
MissionSpec loadMission(const std::string& path);
/// Re-seeds every random source of the mission from `seed` (the CLI's --seed).
void applySeed(MissionSpec& mission, std::uint64_t seed);

}  // namespace samfov::mission
