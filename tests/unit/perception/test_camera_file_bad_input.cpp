// Issue 14 at the camera files (OpenCV FileStorage and Kalibr) and the image reader: a directory
// where the file belongs, a duplicate key, an image size no camera has; each one line naming the
// file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "samfov/core/error.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/image_io.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

const std::string kCalibration = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

class CameraFileBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs each TEST as its own process, in parallel.
    dir_ = fs::path(SAMFOV_BINARY_DIR) / "tests" /
           ("camera_file_bad_input_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "folder.yaml");
  }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  template <typename Fn>
  static std::string errorOf(Fn&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  static void expectMentions(const std::string& message, std::initializer_list<std::string> words) {
    ASSERT_FALSE(message.empty()) << "no samfov::Error";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
  }
  fs::path dir_;
};

TEST_F(CameraFileBadInput, ValidFileLoads) {
  EXPECT_NO_THROW(loadCameraCalibration(write("ok.yaml", kCalibration)));
}

TEST_F(CameraFileBadInput, DirectoryIsNamed) {
  const std::string folder = (dir_ / "folder.yaml").string();
  expectMentions(errorOf([&] { loadCameraCalibration(folder); }), {folder, "is a directory"});
  expectMentions(errorOf([&] { loadKalibrCamchain(folder); }), {folder, "is a directory"});
  expectMentions(errorOf([&] { loadGrayImage(folder); }), {folder, "is a directory"});
}

TEST_F(CameraFileBadInput, DuplicateKeyIsRefused) {
  // OpenCV keeps both and reads one: the second image_width would be silently dropped.
  const std::string top = write("dup.yaml", kCalibration + "image_width: 1280\n");
  expectMentions(errorOf([&] { loadCameraCalibration(top); }),
                 {top, "image_width", "duplicate key"});
  std::string nested = kCalibration;
  nested.replace(nested.find("   dt: d\n   data: [ 500."), 9, "   dt: d\n   rows: 3\n");
  const std::string inner = write("dup_nested.yaml", nested);
  expectMentions(errorOf([&] { loadCameraCalibration(inner); }),
                 {inner, "camera_matrix.rows", "duplicate key"});
}

// Found by tests/fuzz (findings/camera_yaml): a root that is a list made OpenCV throw its own
// cv::Exception out of loadCameraCalibration.
TEST_F(CameraFileBadInput, RootThatIsNotAMapIsNamed) {
  const std::string list = write("list.yaml", "%YAML:1.0\n---\n- 1\n- 2\n");
  expectMentions(errorOf([&] { loadCameraCalibration(list); }), {list, "expected a map"});
  const std::string scalar = write("scalar.yaml", "%YAML:1.0\n---\n42\n");
  EXPECT_THROW(loadCameraCalibration(scalar), Error);
  for (const char* name : {"root_sequence_fuzzed.yaml", "root_sequence_min.yaml"}) {
    const std::string found =
        std::string(SAMFOV_SOURCE_DIR) + "/tests/fuzz/findings/camera_yaml/" + name;
    if (!fs::exists(found)) continue;
    EXPECT_THROW(loadCameraCalibration(found), Error) << found;
  }
}

// 100000 nested [ crashed OpenCV's recursive YAML parser (SIGSEGV); camera files are now read
// with yaml-cpp, which refuses the depth.
TEST_F(CameraFileBadInput, DeepNestingIsAnErrorNotACrash) {
  const std::string deep = write("deep.yaml", "%YAML:1.0\n---\na: " + std::string(100000, '[') +
                                                  std::string(100000, ']') + "\n");
  expectMentions(errorOf([&] { loadCameraCalibration(deep); }), {deep, "YAML syntax error"});
  // Brackets inside a comment or a quoted string do not count.
  const std::string quoted =
      write("quoted.yaml", kCalibration + "camera_name: \"" + std::string(100, '[') + "\"\n# " +
                               std::string(100, '{') + "\n");
  EXPECT_NO_THROW(loadCameraCalibration(quoted));
}

// tests/fuzz/regressions/camera_yaml: mangled copies of calib/*.yaml on which OpenCV's
// FileStorage parser threw std::length_error (exit 2, "internal error") or looped for ever.
TEST_F(CameraFileBadInput, FuzzedFilesAreErrorsNotHangsOrForeignExceptions) {
  const fs::path dir = fs::path(SAMFOV_SOURCE_DIR) / "tests/fuzz/regressions/camera_yaml";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no " << dir;
  int files = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    ++files;
    try {
      loadCameraCalibration(entry.path().string());
    } catch (const Error&) {
    }  // anything else fails the test; a hang hits ctest's timeout
  }
  EXPECT_GT(files, 0);
  // A calib/ file mangled as the fuzzer did: a key inside a matrix and text after the data.
  std::string mangled = kCalibration;
  mangled.replace(mangled.find("   dt: d\n   data: [ 500."), 9, "   : flange (480\x18with\n");
  EXPECT_THROW(loadCameraCalibration(write("mangled.yaml", mangled)), Error);
}

TEST_F(CameraFileBadInput, ImageSizeIsBounded) {
  std::string huge = kCalibration;
  huge.replace(huge.find("640"), 3, "2000000000");
  const std::string path = write("huge.yaml", huge);
  expectMentions(errorOf([&] { loadCameraCalibration(path); }), {path, "image_width", "1..32768"});
}

// A small file whose header claims a huge image (a decompression bomb) is refused before
// OpenCV allocates it; the same image with its true size loads.
TEST_F(CameraFileBadInput, ImageHeaderClaimingAHugeSizeIsRefused) {
  const cv::Mat small(48, 64, CV_8UC1, cv::Scalar(128));
  for (const std::string ext : {".png", ".jpg"}) {
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(ext, small, bytes));
    const std::string ok = write("small" + ext, std::string(bytes.begin(), bytes.end()));
    const GrayImage image = loadGrayImage(ok);
    EXPECT_EQ(image.width, 64);
    EXPECT_EQ(image.height, 48);
    if (ext == ".png") {
      // IHDR: width at bytes 16..19, height at 20..23 (big-endian): 100000 x 100000.
      for (int at : {16, 20}) {
        bytes[at] = 0x00;
        bytes[at + 1] = 0x01;
        bytes[at + 2] = 0x86;
        bytes[at + 3] = 0xA0;
      }
    } else {
      // The first SOF0 marker (FF C0): height at +5, width at +7: 60000 x 60000.
      std::size_t at = 2;
      while (!(bytes[at] == 0xFF && bytes[at + 1] == 0xC0))
        at += 2 + (bytes[at + 2] << 8 | bytes[at + 3]);
      for (std::size_t field : {at + 5, at + 7}) {
        bytes[field] = 0xEA;
        bytes[field + 1] = 0x60;
      }
    }
    const std::string bomb = write("bomb" + ext, std::string(bytes.begin(), bytes.end()));
    expectMentions(errorOf([&] { loadGrayImage(bomb); }), {bomb, "too large"});
  }
}

}  // namespace
}  // namespace samfov
