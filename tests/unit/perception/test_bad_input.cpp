// Bad input never crashes: missing, empty and truncated image files, unsupported families,
// absurd parameters, degenerate image views.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>

#include "samfov/core/error.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/image_io.hpp"

namespace samfov {
namespace {

const std::string kData = std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/";

std::string tempPath(const std::string& name) {
  return std::string(SAMFOV_BINARY_DIR) + "/tests/perception_bad_" + name;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void writeTruncated(const std::string& source, const std::string& target, double fraction) {
  std::ifstream in(source, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::ofstream out(target, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * fraction));
}

TEST(PerceptionBadInput, ImageFilesErrorsNameTheFile) {
  const std::string missing = tempPath("missing.png");
  std::remove(missing.c_str());
  EXPECT_NE(errorOf([&] { loadGrayImage(missing); }).find(missing), std::string::npos);

  const std::string empty = tempPath("empty.png");
  std::ofstream(empty).close();
  EXPECT_NE(errorOf([&] { loadGrayImage(empty); }).find("empty"), std::string::npos);

  const std::string png = tempPath("truncated.png");
  writeTruncated(kData + "visp-apriltag/AprilTag.png", png, 0.6);
  const std::string png_error = errorOf([&] { loadGrayImage(png); });
  EXPECT_NE(png_error.find(png), std::string::npos);
  EXPECT_NE(png_error.find("truncated"), std::string::npos) << png_error;

  const std::string jpg = tempPath("truncated.jpg");
  writeTruncated(kData + "apriltag-swarmathon/33369213973_9d9bb4cc96_c.jpg", jpg, 0.5);
  EXPECT_NE(errorOf([&] { loadGrayImage(jpg); }).find("truncated"), std::string::npos);

  const std::string junk = tempPath("junk.png");
  std::ofstream(junk) << "this is not an image";
  EXPECT_NE(errorOf([&] { loadGrayImage(junk); }).find(junk), std::string::npos);

  EXPECT_NO_THROW(loadGrayImage(kData + "visp-apriltag/AprilTag.png"));
}

TEST(PerceptionBadInput, UnsupportedFamilyAndAbsurdParametersAreErrors) {
  AprilTagParams p;
  p.family = "tag99h99";
  const std::string message = errorOf([&] { AprilTagDetector d(p); });
  EXPECT_NE(message.find("family"), std::string::npos) << message;
  EXPECT_NE(message.find("tag99h99"), std::string::npos) << message;

  auto expectError = [](AprilTagParams params, const std::string& field) {
    const std::string m = errorOf([&] { AprilTagDetector d(params); });
    EXPECT_NE(m.find(field), std::string::npos) << m;
  };
  AprilTagParams bad;
  bad.decimate = 0.0;
  expectError(bad, "decimate");
  bad.decimate = std::nan("");
  expectError(bad, "decimate");
  bad.decimate = 1e6;
  expectError(bad, "decimate");
  bad = AprilTagParams();
  bad.sigma = -1.0;
  expectError(bad, "sigma");
  bad = AprilTagParams();
  bad.threads = 0;
  expectError(bad, "threads");
  bad.threads = 100000;
  expectError(bad, "threads");
  bad = AprilTagParams();
  bad.max_hamming = 9;
  expectError(bad, "max_hamming");

  for (const std::string& family : supportedAprilTagFamilies()) {
    AprilTagParams ok;
    ok.family = family;
    ok.max_hamming = 0;
    EXPECT_NO_THROW(AprilTagDetector d(ok)) << family;
  }
}

TEST(PerceptionBadInput, DegenerateImagesGiveNoDetections) {
  AprilTagDetector detector(AprilTagParams{});
  EXPECT_TRUE(detector.detect(GrayImageView{nullptr, 640, 480, 640}).empty());
  std::vector<std::uint8_t> tiny(9, 0);
  EXPECT_TRUE(detector.detect(GrayImageView{tiny.data(), 0, 0, 0}).empty());
  EXPECT_TRUE(detector.detect(GrayImageView{tiny.data(), 3, 3, 3}).empty());
  EXPECT_TRUE(detector.detect(GrayImageView{tiny.data(), 3, 3, 1}).empty());  // stride < width
  EXPECT_TRUE(detector.detectInRegion(GrayImageView{tiny.data(), 3, 3, 3}, 10, 10, 5, 5).empty());
  std::vector<std::uint8_t> noise(320 * 240);
  std::mt19937 rng(5);
  for (auto& v : noise) v = static_cast<std::uint8_t>(rng() & 0xFF);
  EXPECT_NO_THROW(detector.detect(GrayImageView{noise.data(), 320, 240, 320}));
  EXPECT_NO_THROW(
      detector.detectInRegion(GrayImageView{noise.data(), 320, 240, 320}, -50, -50, 1000, 1000));
}

TEST(PerceptionBadInput, BlurDoesNotModifyTheCallersImage) {
  const GrayImage image = loadGrayImage(kData + "visp-apriltag/AprilTag.png");
  const std::vector<std::uint8_t> before = image.pixels;
  AprilTagParams p;
  p.decimate = 1.0;
  p.sigma = 0.8;
  AprilTagDetector detector(p);
  const auto detections = detector.detect(image.view());
  EXPECT_EQ(image.pixels, before);
  EXPECT_EQ(detections.size(), 12u);
}

}  // namespace
}  // namespace samfov
