// Scene loader: the default scene, and errors that name the file and the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/model/scene.hpp"

namespace samfov {
namespace {

std::string defaultSceneText() {
  std::ifstream in(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Writes `text` to a temporary scene file, loads it and returns the error message.
std::string sceneError(const std::string& text, std::string* path_out) {
  static int counter = 0;  // with the pid: ctest runs each TEST as its own process, in parallel
  const std::string path = ::testing::TempDir() + "samfov_scene_" + std::to_string(getpid()) + "_" +
                           std::to_string(counter++) + ".yaml";
  {
    std::ofstream out(path);
    out << text;
  }
  *path_out = path;
  std::string message;
  try {
    loadScene(path);
  } catch (const Error& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

void expectSceneError(const std::string& text, std::initializer_list<const char*> words) {
  std::string path;
  const std::string message = sceneError(text, &path);
  ASSERT_FALSE(message.empty()) << "no samfov::Error";
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
}

TEST(SceneTest, DefaultSceneLoads) {
  const Scene scene = loadScene(defaultScenePath());
  EXPECT_EQ(scene.family, "tag36h11");
  EXPECT_GE(scene.tags.size(), 2u);
  EXPECT_GT(scene.hole_diameter_m, 0.0);
  EXPECT_GT(scene.hole_depth_m, 0.0);
  EXPECT_TRUE((scene.box_size_m.array() > 0.0).all());
  // The box stands on the floor: its top face (O) is box height above it.
  EXPECT_NEAR(scene.T_W_O.translation().z() - scene.floor_z_m, scene.box_size_m.z(), 1e-12);
  // Tags and the hole lie on the top face, inside it, without overlapping each other or the hole.
  for (const TagMarker& tag : scene.tags) {
    for (const Eigen::Vector3d& c : tagCornersInBox(tag)) {
      EXPECT_NEAR(c.z(), 0.0, 1e-12);
      EXPECT_LE(std::abs(c.x()), 0.5 * scene.box_size_m.x() + 1e-12);
      EXPECT_LE(std::abs(c.y()), 0.5 * scene.box_size_m.y() + 1e-12);
    }
    // Facing up: the tag's z axis (into the face) points down into the box.
    EXPECT_NEAR(tag.T_O_tag.linear().col(2).z(), -1.0, 1e-12);
    const double to_hole = (tag.T_O_tag.translation() - scene.hole_center_O).head<2>().norm();
    EXPECT_GT(to_hole, 0.5 * std::sqrt(2.0) * tag.size_m + 0.5 * scene.hole_diameter_m);
    EXPECT_EQ(scene.findTag(tag.id), &tag);
  }
  EXPECT_EQ(scene.findTag(12345), nullptr);
  EXPECT_LT((scene.T_W_H().translation() - scene.T_W_O * scene.hole_center_O).norm(), 1e-12);
}

TEST(SceneTest, TagCornersFollowApriltagOrder) {
  const auto c = tagCornersInTag(0.08);
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(-0.04, 0.04, 0)));
  EXPECT_TRUE(c[1].isApprox(Eigen::Vector3d(0.04, 0.04, 0)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector3d(0.04, -0.04, 0)));
  EXPECT_TRUE(c[3].isApprox(Eigen::Vector3d(-0.04, -0.04, 0)));
}

TEST(SceneTest, UnknownKeyIsAnError) {
  expectSceneError(defaultSceneText() + "colour: red\n", {"colour", "unknown key"});
  expectSceneError(replaceOnce(defaultSceneText(), "depth_m: 0.060", "depth_m: 0.060\n  depht: 1"),
                   {"hole.depht", "unknown key"});
}

TEST(SceneTest, MissingFieldIsAnError) {
  expectSceneError(replaceOnce(defaultSceneText(), "  diameter_m: 0.030\n", ""),
                   {"hole.diameter_m", "missing"});
  expectSceneError(replaceOnce(defaultSceneText(), "size_m: [0.40, 0.30, 0.30]", "foo: 1"),
                   {"box.foo"});
}

TEST(SceneTest, NegativeOrBadValuesAreErrors) {
  expectSceneError(replaceOnce(defaultSceneText(), "[0.40, 0.30, 0.30]", "[0.40, -0.30, 0.30]"),
                   {"box.size_m", "positive"});
  expectSceneError(
      replaceOnce(defaultSceneText(), "{id: 1, size_m: 0.080", "{id: 1, size_m: -0.08"),
      {"tags[1].size_m", "positive"});
  expectSceneError(replaceOnce(defaultSceneText(), "depth_m: 0.060", "depth_m: abc"),
                   {"hole.depth_m", "number"});
  expectSceneError(replaceOnce(defaultSceneText(), "{id: 1,", "{id: 0,"),
                   {"tags[1].id", "duplicate"});
  expectSceneError(replaceOnce(defaultSceneText(), "[0.40, 0.30, 0.30]", "[0.40, 0.30]"),
                   {"box.size_m", "3 values"});
}

TEST(SceneTest, MissingFileAndSyntaxError) {
  try {
    loadScene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.yaml"), std::string::npos);
  }
  expectSceneError("box: [1, 2\n", {"syntax"});
}

}  // namespace
}  // namespace samfov
