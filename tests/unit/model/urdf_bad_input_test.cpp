// Issue 14: a URDF whose numbers urdfdom could not parse, or whose inertia no rigid body has, is
// refused with one line naming the file, the link and the field (it used to load with the bad
// field left at zero, rc 0). Also a directory where the URDF belongs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "unit/model/model_test_util.hpp"

namespace samfov {
namespace {

std::string samUrdfText() {
  std::ifstream in(test::samUrdfPath());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The SAM URDF with `from` (found exactly once) replaced by `to`.
std::string samWith(const std::string& from, const std::string& to) {
  std::string text = samUrdfText();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string loadError(const std::string& xml) {
  try {
    loadUrdfString(xml, "bad.urdf");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectMentions(const std::string& message, std::initializer_list<const char*> words) {
  ASSERT_FALSE(message.empty()) << "loaded without an error";
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
}

// lwr_link_6's inertial (unique in sam.urdf).
const char* kLink6Mass = "<mass value=\"1.1\"/>";
const char* kLink6Inertia =
    "<inertia ixx=\"0.00286\" ixy=\"0\" ixz=\"0\" iyy=\"0.00286\" iyz=\"0\" izz=\"0.00286\"/>";

TEST(UrdfBadInputTest, ShippedModelsLoad) {
  EXPECT_NO_THROW(loadUrdf(test::samUrdfPath()));
  EXPECT_NO_THROW(
      loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/sam_coaxial_mount.urdf"));
}

TEST(UrdfBadInputTest, NanMassOrInertiaIsRefused) {
  // urdfdom logs the parse error and still returns a model with the field at zero.
  expectMentions(loadError(samWith(kLink6Mass, "<mass value=\"nan\"/>")),
                 {"bad.urdf", "mass", "lwr_link_6"});
  expectMentions(loadError(samWith(kLink6Inertia,
                                   "<inertia ixx=\"nan\" ixy=\"0\" ixz=\"0\" iyy=\"0.00286\" "
                                   "iyz=\"0\" izz=\"0.00286\"/>")),
                 {"bad.urdf", "ixx", "lwr_link_6"});
  expectMentions(loadError(samWith(kLink6Mass, "<mass value=\"heavy\"/>")),
                 {"bad.urdf", "mass", "lwr_link_6"});
  expectMentions(loadError(samWith(kLink6Mass, "<mass value=\"1e999\"/>")),
                 {"bad.urdf", "mass", "lwr_link_6"});
}

TEST(UrdfBadInputTest, NegativeMassIsRefused) {
  expectMentions(loadError(samWith(kLink6Mass, "<mass value=\"-1.1\"/>")),
                 {"bad.urdf", "lwr_link_6", "mass"});
}

TEST(UrdfBadInputTest, NonPhysicalInertiaIsRefused) {
  // A negative moment: not positive definite.
  expectMentions(loadError(samWith(kLink6Inertia,
                                   "<inertia ixx=\"-0.00286\" ixy=\"0\" ixz=\"0\" iyy=\"0.00286\" "
                                   "iyz=\"0\" izz=\"0.00286\"/>")),
                 {"bad.urdf", "lwr_link_6", "<inertia>", "positive definite"});
  // All zero with a mass of 1.1 kg: not positive definite either.
  expectMentions(loadError(samWith(kLink6Inertia,
                                   "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" "
                                   "izz=\"0\"/>")),
                 {"lwr_link_6", "positive definite"});
  // Positive definite through a product of inertia too large: eigenvalue < 0.
  expectMentions(
      loadError(samWith(kLink6Inertia,
                        "<inertia ixx=\"0.00286\" ixy=\"0.01\" ixz=\"0\" iyy=\"0.00286\" "
                        "iyz=\"0\" izz=\"0.00286\"/>")),
      {"lwr_link_6", "positive definite"});
  // Positive moments that violate the triangle inequality (ixx > iyy + izz).
  expectMentions(loadError(samWith(kLink6Inertia,
                                   "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.00286\" "
                                   "iyz=\"0\" izz=\"0.00286\"/>")),
                 {"lwr_link_6", "triangle inequality"});
  // On the edge of the triangle inequality (a thin rod: ixx = iyy, izz = 0 is a limit) it loads:
  // the tool's own inertia is close to a rod's.
  EXPECT_EQ(loadError(samWith(kLink6Inertia,
                              "<inertia ixx=\"0.004\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" "
                              "izz=\"0.002\"/>")),
            "");
}

TEST(UrdfBadInputTest, NanElsewhereIsRefused) {
  // Any error urdfdom logs is an error, wherever it is (here a joint origin and a limit).
  expectMentions(loadError(samWith("<limit lower=\"-3.14159\"", "<limit lower=\"nan\"")),
                 {"bad.urdf", "malformed URDF"});
  expectMentions(
      loadError(samWith("effort=\"100\" velocity=\"3.56047\"", "effort=\"100\" velocity=\"fast\"")),
      {"bad.urdf", "malformed URDF"});
}

// 200000 nested elements crashed urdfdom's recursive XML parser (a stack overflow, SIGSEGV).
TEST(UrdfBadInputTest, DeepNestingIsAnErrorNotACrash) {
  std::string xml = "<?xml version=\"1.0\"?><!-- <a><a><a> --><robot name=\"x\">";
  for (int i = 0; i < 200000; ++i) xml += "<a>";
  for (int i = 0; i < 200000; ++i) xml += "</a>";
  xml += "</robot>";
  expectMentions(loadError(xml), {"bad.urdf", "nested deeper than 100"});
  // The shipped URDF, with its comments and self-closing elements, is far from the limit.
  EXPECT_EQ(loadError(samUrdfText()), "");
}

TEST(UrdfBadInputTest, DirectoryIsNamed) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "samfov_urdf_bad_input_dir.urdf";
  std::filesystem::create_directories(dir);
  try {
    loadUrdf(dir.string());
    FAIL() << "a directory loaded";
  } catch (const Error& e) {
    expectMentions(e.what(), {"samfov_urdf_bad_input_dir.urdf", "is a directory"});
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace samfov
