// URDF loader: the default model's structure, and every error path names the file and the element.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "unit/model/model_test_util.hpp"

namespace samfov {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string samUrdfText() { return readFile(test::samUrdfPath()); }

/// Replaces the one occurrence of `from` (the test fails if it is not there exactly once).
std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Loads and returns the samfov::Error message (empty when nothing was thrown).
std::string loadError(const std::string& xml, const std::string& name = "broken.urdf") {
  try {
    loadUrdfString(xml, name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectMentions(const std::string& message, std::initializer_list<const char*> words) {
  EXPECT_FALSE(message.empty()) << "no samfov::Error thrown";
  EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
  for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << message;
}

TEST(UrdfLoaderTest, DefaultModelStructure) {
  const RobotModel& model = test::samModel();
  EXPECT_EQ(model.root_link, "world");
  const char* joints[kDof] = {"base_yaw", "a1", "a2", "e1", "a3", "a4", "a5", "a6"};
  for (int i = 0; i < kDof; ++i) EXPECT_EQ(model.bodies[i].joint_name, joints[i]);
  // Every URDF link appears as a frame.
  for (const char* link : {"world", "platform", "lwr_base", "lwr_link_1", "lwr_link_7",
                           "lwr_flange", "tool", "tool_tip", "cam0_optical", "cam1_optical"}) {
    EXPECT_GE(model.findFrame(link), 0) << link;
  }
  EXPECT_EQ(model.frames[model.ee_frame].name, "tool_tip");
  EXPECT_EQ(model.frames[model.arm_base_frame].body, 0);
  // The limits (deg) and torques of docs/architecture.md, Robot model.
  const double deg = M_PI / 180.0;
  const double limits_deg[7] = {170, 120, 170, 120, 170, 120, 170};
  const double efforts[7] = {176, 176, 100, 100, 100, 38, 38};
  const double vel_deg[7] = {110, 110, 128, 128, 204, 184, 184};
  for (int i = 0; i < 7; ++i) {
    const JointLimits& l = model.bodies[i + 1].limits;
    EXPECT_NEAR(l.upper, limits_deg[i] * deg, 1e-4);
    EXPECT_NEAR(l.lower, -limits_deg[i] * deg, 1e-4);
    EXPECT_DOUBLE_EQ(l.effort, efforts[i]);
    EXPECT_NEAR(l.velocity, vel_deg[i] * deg, 1e-4);
  }
  // Every arm link 1..6 and the arm base and the peg carry a collision capsule.
  for (const char* link : {"lwr_base", "lwr_link_1", "lwr_link_2", "lwr_link_3", "lwr_link_4",
                           "lwr_link_5", "lwr_link_6", "tool"}) {
    bool found = false;
    for (const Capsule& c : model.capsules) found = found || c.link_name == link;
    EXPECT_TRUE(found) << link;
  }
  EXPECT_THROW(model.frameId("no_such_link"), Error);
}

// The robot description names the links that play samfov's roles: a renamed tool tip is found
// through it, its absence is an error naming the role (no silent fallback to the last link), and
// a `joints` list must be the chain's order.
TEST(UrdfLoaderTest, RobotDescriptionNamesTheRoles) {
  const std::string dir = ::testing::TempDir();
  const std::string urdf = dir + "samfov_desc_robot.urdf";
  const std::string desc = dir + "samfov_desc_robot.robot.yaml";
  std::remove(desc.c_str());
  {
    std::ofstream out(urdf);
    std::string text =
        replaceOnce(samUrdfText(), "<link name=\"tool_tip\"/>", "<link name=\"my_tip\"/>");
    out << replaceOnce(text, "<child link=\"tool_tip\"/>", "<child link=\"my_tip\"/>");
  }
  try {
    loadUrdf(urdf);
    ADD_FAILURE() << "no error without a description";
  } catch (const Error& e) {
    expectMentions(e.what(), {urdf.c_str(), "'tool_tip'", "samfov_desc_robot.robot.yaml"});
  }
  std::ofstream(desc) << "urdf: samfov_desc_robot.urdf\nframes:\n  tool_tip: my_tip\n";
  const RobotModel beside = loadUrdf(urdf);
  EXPECT_EQ(beside.frames[beside.ee_frame].name, "my_tip");
  EXPECT_EQ(beside.description_file, desc);
  const RobotModel direct = loadUrdf(desc);  // the description itself as the path
  EXPECT_EQ(direct.frames[direct.ee_frame].name, "my_tip");
  EXPECT_EQ(direct.frames[direct.flange_frame].name, "lwr_flange");  // SAM's default

  std::ofstream(desc) << "urdf: samfov_desc_robot.urdf\nframes:\n  tool_tip: my_tip\n"
                         "joints: [base_yaw, a1, a2, a3, e1, a4, a5, a6]\n";
  try {
    loadUrdf(urdf);
    ADD_FAILURE() << "no error for a joint order that differs from the chain";
  } catch (const Error& e) {
    expectMentions(e.what(), {"joint 3", "'e1'", "'a3'"});
  }
  std::ofstream(desc) << "urdf: samfov_desc_robot.urdf\nframes:\n  tool_tip: my_tip\n"
                         "  platfrom: platform\n";
  try {
    loadUrdf(urdf);
    ADD_FAILURE() << "no error for an unknown role";
  } catch (const Error& e) {
    expectMentions(e.what(), {desc.c_str(), "platfrom"});
  }
  std::ofstream(desc) << "urdf: other.urdf\n";
  try {
    loadUrdf(urdf);
    ADD_FAILURE() << "no error for a description of another URDF";
  } catch (const Error& e) {
    expectMentions(e.what(), {desc.c_str(), "other.urdf"});
  }
  std::remove(desc.c_str());
  std::remove(urdf.c_str());
  // SAM's own description beside models/sam.urdf lists the chain the default model has.
  EXPECT_NE(test::samModel().description_file.find("sam.robot.yaml"), std::string::npos);
}

TEST(UrdfLoaderTest, JointLimitsAreInclusive) {
  const RobotModel& model = test::samModel();
  VectorN q = model.upperLimits();
  EXPECT_EQ(firstJointOutsideLimits(model, q), -1);
  EXPECT_EQ(firstJointOutsideLimits(model, model.lowerLimits()), -1);
  q[3] = std::nextafter(q[3], 10.0);
  EXPECT_EQ(firstJointOutsideLimits(model, q), 3);
  expectMentions(jointLimitMessage(model, q, 3), {"joint 3", "'e1'", "[-170, 170] deg"});
  q = VectorN::Zero();
  q[5] = std::nan("");
  EXPECT_EQ(firstJointOutsideLimits(model, q), 5);
}

TEST(UrdfLoaderTest, MissingFile) {
  const std::string path = "/nonexistent/dir/missing.urdf";
  try {
    loadUrdf(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    expectMentions(e.what(), {"/nonexistent/dir/missing.urdf", "cannot open"});
  }
}

TEST(UrdfLoaderTest, MalformedXml) {
  const std::string text = samUrdfText();
  expectMentions(loadError(text.substr(0, text.size() / 2)), {"broken.urdf", "malformed"});
  expectMentions(loadError("<robot name=\"x\"><link name=\"a\"></robot>"),
                 {"broken.urdf", "malformed"});
  expectMentions(loadError("not xml at all"), {"broken.urdf", "malformed"});
}

TEST(UrdfLoaderTest, FileNameAppearsForFilesOnDisk) {
  const std::string path = ::testing::TempDir() + "samfov_loader_bad.urdf";
  {
    std::ofstream out(path);
    out << replaceOnce(samUrdfText(), "<joint name=\"a5\" type=\"revolute\">",
                       "<joint name=\"a5\" type=\"prismatic\">");
  }
  try {
    loadUrdf(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    expectMentions(e.what(), {path.c_str(), "'a5'", "unsupported joint type"});
  }
  std::remove(path.c_str());
}

TEST(UrdfLoaderTest, BranchingChain) {
  const std::string extra =
      "<joint name=\"branch\" type=\"revolute\"><parent link=\"lwr_link_3\"/>"
      "<child link=\"extra\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>"
      "<link name=\"extra\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>"
      "</inertial></link></robot>";
  expectMentions(loadError(replaceOnce(samUrdfText(), "</robot>", extra)),
                 {"broken.urdf", "'branch'", "one chain"});
}

TEST(UrdfLoaderTest, MissingInertialOnAMovingLink) {
  const std::string inertial =
      "<inertial>\n      <origin xyz=\"0 -0.06 0.07\" rpy=\"0 0 0\"/>\n      <mass "
      "value=\"2.35\"/>\n"
      "      <inertia ixx=\"0.01606\" ixy=\"0\" ixz=\"0\" iyy=\"0.00352\" iyz=\"0\" "
      "izz=\"0.01394\"/>\n"
      "    </inertial>";
  expectMentions(loadError(replaceOnce(samUrdfText(), inertial, "")),
                 {"broken.urdf", "'lwr_link_4'", "<inertial>"});
}

TEST(UrdfLoaderTest, UnsupportedJointType) {
  expectMentions(loadError(replaceOnce(samUrdfText(), "<joint name=\"a5\" type=\"revolute\">",
                                       "<joint name=\"a5\" type=\"prismatic\">")),
                 {"broken.urdf", "'a5'", "unsupported joint type"});
  expectMentions(loadError(replaceOnce(samUrdfText(), "<joint name=\"e1\" type=\"revolute\">",
                                       "<joint name=\"e1\" type=\"continuous\">")),
                 {"broken.urdf", "'e1'", "unsupported joint type"});
}

TEST(UrdfLoaderTest, MissingLimit) {
  // urdfdom itself rejects a revolute joint without <limit>; its reason must reach the message.
  const std::string limit =
      "<limit lower=\"-2.0944\" upper=\"2.0944\" effort=\"176\" velocity=\"1.91986\"/>";
  std::string text = samUrdfText();
  const std::size_t a2 = text.find("<joint name=\"a2\"");
  ASSERT_NE(a2, std::string::npos);
  const std::size_t at = text.find(limit, a2);
  ASSERT_NE(at, std::string::npos);
  text.erase(at, limit.size());
  expectMentions(loadError(text), {"broken.urdf", "a2", "limit"});
}

TEST(UrdfLoaderTest, InvalidLimit) {
  expectMentions(loadError(replaceOnce(
                     samUrdfText(), "<limit lower=\"-3.14159\" upper=\"3.14159\" effort=\"200\"",
                     "<limit lower=\"3.14159\" upper=\"-3.14159\" effort=\"200\"")),
                 {"broken.urdf", "'base_yaw'", "<limit>"});
}

TEST(UrdfLoaderTest, WrongJointCount) {
  // A6 made fixed: 7 revolute joints.
  const std::string fewer = replaceOnce(samUrdfText(), "<joint name=\"a6\" type=\"revolute\">",
                                        "<joint name=\"a6\" type=\"fixed\">");
  expectMentions(loadError(fewer), {"broken.urdf", "revolute", "expected 8", "found 7"});
  // A ninth revolute joint at the end of the chain.
  const std::string ninth =
      "<joint name=\"a7\" type=\"revolute\"><parent link=\"tool_tip\"/><child link=\"extra\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>"
      "</joint><link name=\"extra\"><inertial><mass value=\"0.1\"/>"
      "<inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/>"
      "</inertial></link></robot>";
  expectMentions(loadError(replaceOnce(samUrdfText(), "</robot>", ninth)),
                 {"broken.urdf", "'a7'", "more than 8"});
}

TEST(UrdfLoaderTest, NonPositiveMass) {
  expectMentions(
      loadError(replaceOnce(samUrdfText(), "<mass value=\"1.1\"/>", "<mass value=\"0.0\"/>")),
      {"broken.urdf", "'lwr_link_6'", "mass"});
}

}  // namespace
}  // namespace samfov
