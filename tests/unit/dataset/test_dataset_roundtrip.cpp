// Writer -> reader round trip of the ASL/EuRoC layout: the values, the timestamps, sensor.yaml
// read back into the same camera, the file as an independent YAML parser sees EuRoC's keys, and
// calibration's dataset poses (an older reader of the layout) on the writer's files.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <random>

#include "dataset_test_util.hpp"
#include "samfov/calibration/robot_poses.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/dataset_writer.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/dataset/joint_interpolation.hpp"
#include "samfov/dataset/sensor_yaml.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"

namespace samfov::dataset {
namespace {

namespace fs = std::filesystem;

CameraSensor sensorOf(const std::string& file, double rate_hz) {
  CameraSensor s;
  s.camera = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/" + file);
  s.rate_hz = rate_hz;
  s.comment = s.camera.name + " (samfov test)";
  return s;
}

VectorN randomQ(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VectorN q;
  for (int i = 0; i < kDof; ++i) q[i] = u(rng);
  return q;
}

struct Written {
  std::vector<CameraSensor> sensors;
  std::vector<JointSample> joints;
  std::vector<GroundTruthSample> truth;
  std::vector<std::int64_t> image_ns;
};

/// 4 exposures of both cameras at 30 Hz (mid-exposure), joints at 1 kHz, truth per exposure.
Written writeSample(const std::string& dir) {
  Written w;
  w.sensors = {sensorOf("cam0.yaml", 30.0), sensorOf("cam1.yaml", 30.0)};
  Eigen::Isometry3d T_true = w.sensors[0].camera.T_mount_C;
  T_true.translation() += Eigen::Vector3d(0.001, -0.002, 0.0005);
  w.sensors[0].T_BS_true = T_true;
  w.sensors[1].camera.distortion[4] = 0.0123;  // a k3, written as samfov's extra key
  DatasetWriterOptions options;
  options.joint_imu_columns = true;
  DatasetWriter writer(dir, w.sensors, options);
  std::mt19937_64 rng(7);
  const Scene scene = loadScene(defaultScenePath());
  for (int k = 0; k <= 120; ++k) {
    JointSample s;
    s.timestamp_ns = kRecordingEpochNs + k * 1000000LL;
    s.q = randomQ(rng, 1.0);
    s.qd = randomQ(rng, 0.5);
    s.imu_roll = 1e-3 * k;
    s.imu_pitch = -2e-3 * k;
    writer.addJointState(s);
    w.joints.push_back(s);
    if (k % 33 == 0) {  // 30 Hz: the exposures at 0, 33, 66, 99 ms
      for (std::size_t c = 0; c < 2; ++c) {
        const std::vector<std::uint8_t> img = test::rampImage(64, 48, k + static_cast<int>(c));
        writer.addImage(c, s.timestamp_ns, img.data(), 64, 48, 64);
      }
      GroundTruthSample g;
      g.timestamp_ns = s.timestamp_ns;
      g.T_W_O = scene.T_W_O;
      g.T_W_H = scene.T_W_H();
      g.T_W_C["cam0"] = Eigen::Translation3d(0.1 * k, 0.2, 1.5) *
                        Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX());
      g.platform_roll = 0.01;
      g.platform_pitch = -0.02;
      writer.addGroundTruth(g);
      w.truth.push_back(g);
      w.image_ns.push_back(s.timestamp_ns);
    }
  }
  EXPECT_EQ(writer.imagesWritten(0), 4);
  EXPECT_EQ(writer.jointRowsWritten(), 121);
  writer.close();
  return w;
}

TEST(DatasetRoundTrip, ReaderGivesBackWhatTheWriterWrote) {
  const std::string dir = test::datasetTempDir("roundtrip");
  const Written w = writeSample(dir);
  const Dataset ds = loadDataset(dir);
  for (const DatasetIssue& issue : ds.issues) {
    ADD_FAILURE() << toString(issue.reason) << ": " << issue.file << ": " << issue.detail;
  }
  ASSERT_EQ(ds.cameras.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const CameraStream& cam = ds.cameras[c];
    EXPECT_EQ(cam.name, c == 0 ? "cam0" : "cam1");
    ASSERT_EQ(cam.frames.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(cam.frames[i].timestamp_ns, w.image_ns[i]);
      EXPECT_EQ(cam.frames[i].filename, std::to_string(w.image_ns[i]) + ".png");
      const FrameImage img = loadFrameImage(cam.frames[i]);
      ASSERT_TRUE(img.ok) << img.detail;
      EXPECT_EQ(img.image.pixels,
                test::rampImage(64, 48, static_cast<int>(i) * 33 + static_cast<int>(c)));
    }
    // sensor.yaml back into the same camera.
    ASSERT_TRUE(cam.sensor.has_value());
    const CameraModel& in = w.sensors[c].camera;
    const CameraModel& out = cam.sensor->camera;
    EXPECT_EQ(out.name, in.name);
    EXPECT_EQ(out.width, in.width);
    EXPECT_EQ(out.height, in.height);
    EXPECT_EQ(out.fx, in.fx);
    EXPECT_EQ(out.fy, in.fy);
    EXPECT_EQ(out.cx, in.cx);
    EXPECT_EQ(out.cy, in.cy);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(out.distortion[i], in.distortion[i]) << i;
    EXPECT_EQ(out.mount_frame, in.mount_frame);
    EXPECT_TRUE(out.T_mount_C.isApprox(in.T_mount_C, 1e-14));
    EXPECT_EQ(cam.sensor->rate_hz, 30.0);
    EXPECT_EQ(cam.sensor->T_BS_true.has_value(), c == 0);
    if (c == 0) {
      EXPECT_TRUE(cam.sensor->T_BS_true->isApprox(*w.sensors[0].T_BS_true, 1e-14));
    }
  }
  ASSERT_EQ(ds.joints.size(), w.joints.size());
  EXPECT_TRUE(ds.has_joint_rates);
  EXPECT_TRUE(ds.has_imu);
  for (std::size_t i = 0; i < w.joints.size(); ++i) {
    EXPECT_EQ(ds.joints[i].timestamp_ns, w.joints[i].timestamp_ns);
    EXPECT_EQ(ds.joints[i].q, w.joints[i].q);  // %.17g reads back exactly
    EXPECT_EQ(ds.joints[i].qd, w.joints[i].qd);
    EXPECT_EQ(ds.joints[i].imu_roll, w.joints[i].imu_roll);
  }
  ASSERT_TRUE(ds.has_groundtruth);
  ASSERT_EQ(ds.groundtruth.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const GroundTruthSample& g = ds.groundtruth[i];
    EXPECT_EQ(g.timestamp_ns, w.truth[i].timestamp_ns);
    EXPECT_TRUE(g.T_W_O.isApprox(w.truth[i].T_W_O, 1e-12));
    EXPECT_TRUE(g.T_W_H.isApprox(w.truth[i].T_W_H, 1e-12));
    ASSERT_EQ(g.T_W_C.count("cam0"), 1u);
    EXPECT_EQ(g.T_W_C.count("cam1"), 0u);  // empty cells: no pose
    EXPECT_TRUE(g.T_W_C.at("cam0").isApprox(w.truth[i].T_W_C.at("cam0"), 1e-12));
    EXPECT_EQ(g.platform_roll, 0.01);
  }
}

TEST(DatasetRoundTrip, SensorYamlHasEurocKeysForAnIndependentParser) {
  const std::string dir = test::datasetTempDir("sensor");
  const Written w = writeSample(dir);
  // yaml-cpp directly, as any ASL reader would see the file.
  const YAML::Node y = YAML::LoadFile(dir + "/cam0/sensor.yaml");
  EXPECT_EQ(y["sensor_type"].as<std::string>(), "camera");
  EXPECT_EQ(y["camera_model"].as<std::string>(), "pinhole");
  EXPECT_EQ(y["distortion_model"].as<std::string>(), "radial-tangential");
  EXPECT_EQ(y["rate_hz"].as<double>(), 30.0);
  ASSERT_EQ(y["resolution"].size(), 2u);
  EXPECT_EQ(y["resolution"][0].as<int>(), 1280);
  EXPECT_EQ(y["resolution"][1].as<int>(), 960);
  ASSERT_EQ(y["intrinsics"].size(), 4u);
  const CameraModel& cam = w.sensors[0].camera;
  EXPECT_DOUBLE_EQ(y["intrinsics"][0].as<double>(), cam.fx);
  EXPECT_DOUBLE_EQ(y["intrinsics"][3].as<double>(), cam.cy);
  ASSERT_EQ(y["distortion_coefficients"].size(), 4u);  // k1 k2 p1 p2, as EuRoC
  EXPECT_EQ(y["T_BS"]["cols"].as<int>(), 4);
  EXPECT_EQ(y["T_BS"]["rows"].as<int>(), 4);
  ASSERT_EQ(y["T_BS"]["data"].size(), 16u);
  // Row-major: data[3] is x of the camera in its body, data[12..15] the last row.
  EXPECT_DOUBLE_EQ(y["T_BS"]["data"][3].as<double>(), cam.T_mount_C.translation().x());
  EXPECT_DOUBLE_EQ(y["T_BS"]["data"][4].as<double>(), cam.T_mount_C.linear()(1, 0));
  EXPECT_EQ(y["T_BS"]["data"][15].as<double>(), 1.0);
  // The camera file the robot reads (perception's loader) and sensor.yaml describe one camera.
  const CameraModel loaded =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  EXPECT_EQ(y["intrinsics"][0].as<double>(), loaded.fx);
  EXPECT_EQ(y["mount_frame"].as<std::string>(), "platform");
  // cam1's k3 is an extra key, not a fifth distortion coefficient.
  const YAML::Node y1 = YAML::LoadFile(dir + "/cam1/sensor.yaml");
  EXPECT_EQ(y1["distortion_coefficients"].size(), 4u);
  EXPECT_EQ(y1["distortion_k3"].as<double>(), 0.0123);
  EXPECT_EQ(y1["mount_frame"].as<std::string>(), "lwr_flange");
}

TEST(DatasetRoundTrip, SensorYamlCommentWithYamlSyntaxReadsBack) {
  const std::string dir = test::datasetTempDir("comment");
  CameraSensor s = sensorOf("cam0.yaml", 30.0);
  for (const std::string& comment : {std::string("cam0: lab #2, \"left\""),
                                     std::string("- [x] {y}"), std::string("plain, text")}) {
    s.comment = comment;
    writeSensorYaml(dir + "/sensor.yaml", s);
    EXPECT_EQ(readSensorYaml(dir + "/sensor.yaml", "cam0").comment, comment);
    EXPECT_EQ(YAML::LoadFile(dir + "/sensor.yaml")["comment"].as<std::string>(), comment);
  }
}

TEST(DatasetRoundTrip, CameraCsvIsWhatKalibrBagCreatorExpects) {
  // kalibr_bagcreater takes the stamp from the file name: seconds = all but the last 9 digits,
  // nanoseconds = the last 9, and sorts the names as strings.
  const std::string dir = test::datasetTempDir("kalibr");
  writeSample(dir);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir + "/cam0/data")) {
    names.push_back(e.path().stem().string());
  }
  ASSERT_EQ(names.size(), 4u);
  std::vector<std::string> as_strings = names, as_numbers = names;
  std::sort(as_strings.begin(), as_strings.end());
  std::sort(as_numbers.begin(), as_numbers.end(), [](const std::string& a, const std::string& b) {
    return std::stoll(a) < std::stoll(b);
  });
  EXPECT_EQ(as_strings, as_numbers);
  for (const std::string& n : names) {
    ASSERT_GT(n.size(), 9u);
    const long long sec = std::stoll(n.substr(0, n.size() - 9));
    const long long nsec = std::stoll(n.substr(n.size() - 9));
    EXPECT_EQ(sec * 1000000000LL + nsec, std::stoll(n));
  }
  std::ifstream csv(dir + "/cam0/data.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "#timestamp [ns],filename");
}

TEST(DatasetRoundTrip, JointInterpolationIsLinearAndBounded) {
  std::vector<JointSample> s(2);
  s[0].timestamp_ns = 1000;
  s[1].timestamp_ns = 3000;
  s[0].q.setConstant(1.0);
  s[1].q.setConstant(3.0);
  s[0].qd.setConstant(-1.0);
  s[1].qd.setConstant(1.0);
  JointSample out;
  ASSERT_EQ(interpolateJoints(s, 1500, &out), JointLookup::kOk);
  EXPECT_DOUBLE_EQ(out.q[4], 1.5);
  EXPECT_DOUBLE_EQ(out.qd[4], -0.5);
  EXPECT_EQ(out.timestamp_ns, 1500);
  ASSERT_EQ(interpolateJoints(s, 3000, &out), JointLookup::kOk);
  EXPECT_EQ(out.q, s[1].q);
  EXPECT_EQ(interpolateJoints(s, 999, &out), JointLookup::kOutOfRange);
  EXPECT_EQ(interpolateJoints(s, 3001, &out), JointLookup::kOutOfRange);
  EXPECT_EQ(interpolateJoints(s, 2000, &out, 1999), JointLookup::kGapTooLarge);
  EXPECT_EQ(interpolateJoints({}, 2000, &out), JointLookup::kEmpty);
}

TEST(DatasetRoundTrip, CalibrationDatasetPosesReadTheWritersFiles) {
  const std::string dir = test::datasetTempDir("calib");
  const Written w = writeSample(dir);
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const auto poses = posesFromDataset(dir, "cam1", HandEyeSetup::kEyeInHand, model);
  ASSERT_EQ(poses.size(), 4u);
  RobotData data;
  for (std::size_t i = 0; i < 4; ++i) {
    // The images are exposed at joint sample times: the pose is FK of that sample.
    const auto it = std::find_if(w.joints.begin(), w.joints.end(), [&](const JointSample& j) {
      return j.timestamp_ns == w.image_ns[i];
    });
    ASSERT_NE(it, w.joints.end());
    forwardKinematics(model, data, it->q);
    EXPECT_TRUE(poses[i].T_B_H.isApprox(framePose(model, data, model.flange_frame), 1e-12));
    EXPECT_TRUE(fs::exists(poses[i].image)) << poses[i].image;
  }
}

}  // namespace
}  // namespace samfov::dataset
