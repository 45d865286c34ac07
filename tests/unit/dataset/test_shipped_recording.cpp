// The shipped recording datasets/recordings/yaw_reveal (samfov sim --record, datasets/README.md)
// reads back complete, and samfov's perception sees in it what the README says: the arm hides
// the hole and tags 2, 3 from cam0 at the start, tag 3 appears as the base turns, the arm then
// hides tag 0, and the hole comes into view.
#include <gtest/gtest.h>

#include <set>

#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/dataset/joint_interpolation.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/hole_detector.hpp"

namespace samfov::dataset {
namespace {

const std::string kDir = std::string(SAMFOV_SOURCE_DIR) + "/datasets/recordings/yaw_reveal";

TEST(ShippedRecording, ReadsBackComplete) {
  const Dataset ds = loadDataset(kDir);
  for (const DatasetIssue& issue : ds.issues) {
    ADD_FAILURE() << toString(issue.reason) << ": " << issue.file << ": " << issue.detail;
  }
  ASSERT_EQ(ds.cameras.size(), 2u);
  for (const CameraStream& cam : ds.cameras) {
    ASSERT_EQ(cam.frames.size(), 10u) << cam.name;
    ASSERT_TRUE(cam.sensor.has_value());
    EXPECT_DOUBLE_EQ(cam.sensor->rate_hz, 2.0);  // 30 Hz, every 15th exposure
    for (const Frame& f : cam.frames) {
      JointSample q;
      EXPECT_EQ(interpolateJoints(ds.joints, f.timestamp_ns, &q), JointLookup::kOk);
    }
    const FrameImage last = loadFrameImage(cam.frames.back());
    ASSERT_TRUE(last.ok) << last.detail;
    EXPECT_EQ(last.image.width, cam.sensor->camera.width);
  }
  EXPECT_EQ(ds.joints.size(), 460u);  // 100 Hz over 4.6 s
  EXPECT_EQ(ds.joints[1].timestamp_ns - ds.joints[0].timestamp_ns, 10000000);
  EXPECT_EQ(ds.groundtruth.size(), 10u);
  // The base turns: from 0 to below -75 deg.
  EXPECT_NEAR(ds.joints.front().q[0], 0.0, 1e-6);
  EXPECT_LT(ds.joints.back().q[0], -75.0 * M_PI / 180.0);
}

TEST(ShippedRecording, Cam0SeesTheOcclusionEvents) {
  const Dataset ds = loadDataset(kDir);
  const CameraStream& cam0 = *ds.camera("cam0");
  const Scene scene = loadScene(defaultScenePath());
  AprilTagParams params;
  params.family = scene.family;
  AprilTagDetector detector(params);
  std::vector<std::set<int>> ids;
  std::vector<HoleStatus> holes;
  for (const Frame& f : cam0.frames) {
    const FrameImage img = loadFrameImage(f);
    ASSERT_TRUE(img.ok) << img.detail;
    const std::vector<TagDetection> tags = detector.detect(img.image.view());
    std::set<int> seen;
    for (const TagDetection& t : tags) seen.insert(t.id);
    ids.push_back(seen);
    const BoxPose box = estimateBoxPose(cam0.sensor->camera, scene, tags);
    EXPECT_EQ(box.status, BoxPoseStatus::kOk) << f.filename;
    holes.push_back(detectHole(cam0.sensor->camera, scene, img.image.view(), &box).status);
  }
  EXPECT_EQ(ids.front(), (std::set<int>{0, 1}));  // 2 and 3 behind the forearm
  EXPECT_EQ(holes.front(), HoleStatus::kOccluded);
  EXPECT_EQ(ids[4], (std::set<int>{0, 1, 3}));   // t = 2.0 s: tag 3 in view
  EXPECT_EQ(ids.back(), (std::set<int>{1, 3}));  // the arm now hides tag 0
  EXPECT_EQ(holes.back(), HoleStatus::kFound);
}

}  // namespace
}  // namespace samfov::dataset
