// Detection is the judge: on rendered scenes where the arm hides the hole (and tags) from cam0
// at the start, samfov's own detector finds the tags and the hole at psi*. The objective's
// opinion alone does not count.
#include <gtest/gtest.h>

#include <iostream>

#include "judge_util.hpp"
#include "samfov/fov/fov_optimizer.hpp"
#include "samfov/render/image_files.hpp"

namespace samfov::fov {
namespace {

struct JudgeCase {
  const char* name;
  Eigen::Vector3d box_offset;
  double box_yaw_deg;
  double start_yaw_deg;
};

TEST(FovRenderJudge, TagsAndHoleAreDetectedAtPsiStarWhereTheArmHidThem) {
  const JudgeCase cases[] = {
      {"default", {0, 0, 0}, 0, 0},
      {"box yaw 30", {0, 0, 0}, 30, 0},
      {"box yaw 90", {0, 0, 0}, 90, 0},
      {"start yaw -25", {0, 0, 0}, 0, -25},
      {"box moved +x -y", {0.04, -0.05, 0}, 0, 10},
      {"box moved -x +y, yaw 45", {-0.04, 0.05, 0}, 45, 20},
  };
  int judged = 0, tags_short = 0;
  for (const JudgeCase& c : cases) {
    SCOPED_TRACE(c.name);
    Scene scene = test::defaultScene();
    scene.T_W_O = Eigen::Translation3d(scene.T_W_O.translation() + c.box_offset) *
                  Eigen::AngleAxisd(test::deg(c.box_yaw_deg), Eigen::Vector3d::UnitZ());
    const VectorN q0 = test::startAboveHole(scene, test::deg(c.start_yaw_deg));
    const test::DetectedView before = test::detectInRender(scene, q0);
    // Premise: the arm hides the hole from cam0 at the start.
    ASSERT_FALSE(before.hole_found) << "premise failed: the hole is visible at the start";

    FovOptimizer optimizer(test::samModel(), test::cam0(), test::defaultFovConfig());
    const FovResult r = optimizer.solve(q0, targetsFromScene(scene));
    ASSERT_EQ(r.status, FovStatus::kOk);
    const test::DetectedView after = test::detectInRender(scene, r.q_star);
    std::cout << c.name << ": psi* " << r.psi_star * 180 / M_PI << " deg; tags "
              << before.tags.size() << " -> " << after.tags.size() << ", hole "
              << (before.hole_found      ? "found"
                  : before.hole_spurious ? "spurious"
                                         : "not found")
              << " -> "
              << (after.hole_found      ? "found"
                  : after.hole_spurious ? "spurious"
                                        : "not found")
              << "\n";
    int predicted_tags = 0;
    for (const TagMarker& tag : scene.tags) {
      bool whole = true;
      for (size_t i = 0; i < optimizer.objective().features().size(); ++i) {
        if (optimizer.objective().features()[i].tag_id == tag.id)
          whole = whole && r.view_star.features[i].visible;
      }
      predicted_tags += whole;
    }
    std::cout << "  predicted whole tags at psi*: " << predicted_tags << "\n";
    if (std::getenv("SAMFOV_FOV_JUDGE_DUMP")) {
      writePng8(std::string(std::getenv("SAMFOV_FOV_JUDGE_DUMP")) + "/" + c.name + ".png",
                after.render.width, after.render.height, 3, after.render.rgb);
    }
    EXPECT_TRUE(after.hole_found);
    EXPECT_FALSE(after.hole_spurious);
    // Enough tags for the box pose, and at most one tag fewer than predicted: point features
    // (corners, centre) do not see a link that covers a tag's interior or edge between them
    // (measured: 0 of the 6 cases; with a 36-sample grid 1, the wrist over one tag's edge).
    EXPECT_GE(after.tags.size(), 2u);
    EXPECT_GE(static_cast<int>(after.tags.size()), predicted_tags - 1);
    tags_short += static_cast<int>(after.tags.size()) < predicted_tags;
    ++judged;
  }
  EXPECT_EQ(judged, 6);
  EXPECT_LE(tags_short, 1);
}

}  // namespace
}  // namespace samfov::fov
