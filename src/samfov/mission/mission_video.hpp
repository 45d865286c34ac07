#pragma once
/// @file
/// run.mp4 of a mission: cam0 with the detections, the hole estimate and the FoV score drawn on
/// it, beside cam1 and an external view of the robot, with the mission state as a caption.
/// OpenCV's VideoWriter (mp4v) behind a pimpl, so no OpenCV header leaks out.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace samfov::mission {

/// One RGB image (row-major, 3 bytes per pixel) with what to draw on it.
struct VideoPanel {
  int width = 0;
  int height = 0;
  const std::vector<std::uint8_t>* rgb = nullptr;
  std::vector<std::array<Eigen::Vector2d, 4>> tag_quads;  // detected tags, image pixels
  std::vector<Eigen::Vector2d> hole_detection;  // the detected mouth ellipse, sampled points
  std::vector<Eigen::Vector2d> hole_estimate;   // the tracker's hole projected, sampled points
  std::string title;
};

class MissionVideo {
 public:
  /// Opens `path` for writing at `fps`; each frame is the panels scaled to `panel_height` side
  /// by side above a caption bar. Throws samfov::Error if OpenCV cannot open the file.
  MissionVideo(const std::string& path, double fps, int panel_height = 480);
  ~MissionVideo();
  MissionVideo(const MissionVideo&) = delete;
  MissionVideo& operator=(const MissionVideo&) = delete;

  void add(const std::vector<VideoPanel>& panels, const std::vector<std::string>& caption);
  void close();
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov::mission
