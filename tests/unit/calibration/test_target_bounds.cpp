// Issue 14: calibration target sizes are bounded. An aprilgrid of 65536 x 65536 tags overflowed
// an int (rows * cols) and then ran out of memory; now every size field has a range and the
// error names the field.
#include <gtest/gtest.h>

#include <string>

#include "samfov/calibration/calibration_target.hpp"
#include "samfov/core/error.hpp"

namespace samfov {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseCalibrationTarget(yaml, "t.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectFieldError(const std::string& yaml, const std::string& field) {
  const std::string message = errorOf(yaml);
  ASSERT_FALSE(message.empty()) << "accepted: " << yaml;
  EXPECT_NE(message.find("t.yaml: " + field), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(CalibrationTargetBounds, HugeAprilGridIsRefusedByItsRows) {
  expectFieldError(
      "{type: aprilgrid, rows: 65536, cols: 65536, tag_size_m: 0.02, spacing_ratio: 0.3}", "rows");
  expectFieldError("{type: aprilgrid, rows: 2, cols: 600, tag_size_m: 0.02, spacing_ratio: 0.3}",
                   "cols");
  // rows * cols within int but beyond tag36h11's 587 ids: first_id's range.
  expectFieldError("{type: aprilgrid, rows: 500, cols: 500, tag_size_m: 0.02, spacing_ratio: 0.3}",
                   "first_id");
  // first_id + rows * cols overflowing an int.
  expectFieldError(
      "{type: aprilgrid, rows: 6, cols: 6, tag_size_m: 0.02, spacing_ratio: 0.3, "
      "first_id: 2147483647}",
      "first_id");
}

TEST(CalibrationTargetBounds, SizesHaveRanges) {
  expectFieldError("{type: chessboard, rows: 100000, cols: 9, square_m: 0.02}", "rows");
  expectFieldError("{type: chessboard, rows: 6, cols: -3, square_m: 0.02}", "cols");
  expectFieldError("{type: chessboard, rows: 6, cols: 9, square_m: 1e300}", "square_m");
  expectFieldError("{type: aprilgrid, rows: 6, cols: 6, tag_size_m: 1e9, spacing_ratio: 0.3}",
                   "tag_size_m");
  expectFieldError("{type: aprilgrid, rows: 6, cols: 6, tag_size_m: 0.02, spacing_ratio: 1e9}",
                   "spacing_ratio");
  expectFieldError("{type: aprilgrid, rows: 6, cols: 6, tag_size_m: 0.02, spacing_ratio: .nan}",
                   "spacing_ratio");
  // An integer field beyond int.
  expectFieldError("{type: chessboard, rows: 99999999999, cols: 9, square_m: 0.02}", "rows");
}

TEST(CalibrationTargetBounds, LargestValidTargetsLoadAndTheirTextureIsRefusedNotAllocated) {
  const CalibrationTarget grid = parseCalibrationTarget(
      "{type: aprilgrid, rows: 1, cols: 587, tag_size_m: 10, spacing_ratio: 10}", "t.yaml");
  EXPECT_EQ(grid.pointCount(), 4 * 587);
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 1000, cols: 1000, square_m: 10}", "t.yaml");
  EXPECT_EQ(board.pointCount(), 1000 * 1000);
  // 10 km at 1 mm per pixel would be 1e13 pixels: an error, not an int overflow.
  EXPECT_THROW(makeTargetTexture(board, 0.001, 0.0), Error);
  EXPECT_THROW(makeTargetTexture(grid, 1e-6, 0.0), Error);
}

}  // namespace
}  // namespace samfov
