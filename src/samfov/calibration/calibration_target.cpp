#include "samfov/calibration/calibration_target.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

// tag36h11 (libapriltag): 10 x 10 bits including the 1-bit white border; the black border is the
// inner 8 x 8 and is what tag_size_m measures.
constexpr int kTagTotalBits = 10;
constexpr int kTagBorderBits = 8;
constexpr int kTag36h11Count = 587;
// Bounds of a target file's sizes: a chessboard of up to 1000 x 1000 inner corners, squares and
// tags up to 10 m, so that counts and extents stay far from int overflow and the memory limit.
constexpr int kMaxChessboardCorners = 1000;
constexpr double kMaxSizeM = 10.0;
constexpr double kMaxSpacingRatio = 10.0;

CalibrationTarget parseNode(const yaml::Node& root) {
  if (!root.isMap()) root.fail("expected a map with a `type` key");
  CalibrationTarget target;
  const std::string type = root["type"].asString();
  if (type == "chessboard") {
    root.requireOnlyKeys({"type", "rows", "cols", "square_m"});
    target.type = TargetType::kChessboard;
    target.rows = root["rows"].asInt();
    target.cols = root["cols"].asInt();
    target.square_m = root["square_m"].asDouble();
    const std::string corners =
        "expected 2.." + std::to_string(kMaxChessboardCorners) + " inner corners, got ";
    if (target.rows < 2 || target.rows > kMaxChessboardCorners) {
      root["rows"].fail(corners + std::to_string(target.rows));
    }
    if (target.cols < 2 || target.cols > kMaxChessboardCorners) {
      root["cols"].fail(corners + std::to_string(target.cols));
    }
    if (!(target.square_m > 0.0 && target.square_m <= kMaxSizeM)) {
      root["square_m"].fail("expected a size in metres in (0, 10]");
    }
  } else if (type == "aprilgrid") {
    root.requireOnlyKeys({"type", "rows", "cols", "tag_size_m", "spacing_ratio", "first_id"});
    target.type = TargetType::kAprilGrid;
    target.rows = root["rows"].asInt();
    target.cols = root["cols"].asInt();
    target.tag_size_m = root["tag_size_m"].asDouble();
    target.spacing_ratio = root["spacing_ratio"].asDouble();
    target.first_id = root.getInt("first_id", 0);
    // At most tag36h11's 587 tags in all, so each of rows and cols is in 1..587.
    const std::string tags = "expected 1.." + std::to_string(kTag36h11Count) +
                             " tags (tag36h11 has " + std::to_string(kTag36h11Count) + "), got ";
    if (target.rows < 1 || target.rows > kTag36h11Count) {
      root["rows"].fail(tags + std::to_string(target.rows));
    }
    if (target.cols < 1 || target.cols > kTag36h11Count) {
      root["cols"].fail(tags + std::to_string(target.cols));
    }
    if (!(target.tag_size_m > 0.0 && target.tag_size_m <= kMaxSizeM)) {
      root["tag_size_m"].fail("expected a size in metres in (0, 10]");
    }
    if (!(target.spacing_ratio >= 0.0 && target.spacing_ratio <= kMaxSpacingRatio)) {
      root["spacing_ratio"].fail("expected a ratio in [0, 10]");
    }
    const long long last_id =
        static_cast<long long>(target.first_id) + static_cast<long long>(target.rows) * target.cols;
    if (target.first_id < 0 || last_id > kTag36h11Count) {
      root["first_id"].fail(
          "expected ids first_id .. first_id + rows*cols - 1 within tag36h11's 0.." +
          std::to_string(kTag36h11Count - 1));
    }
  } else {
    root["type"].fail("unknown target type '" + type + "' (expected chessboard or aprilgrid)");
  }
  return target;
}

}  // namespace

int CalibrationTarget::pointCount() const {
  return type == TargetType::kChessboard ? rows * cols : 4 * rows * cols;
}

double CalibrationTarget::tagPitch() const { return tag_size_m * (1.0 + spacing_ratio); }

std::vector<Eigen::Vector3d> CalibrationTarget::points() const {
  std::vector<Eigen::Vector3d> p_T;
  p_T.reserve(pointCount());
  if (type == TargetType::kChessboard) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) p_T.emplace_back(c * square_m, r * square_m, 0.0);
    return p_T;
  }
  const double s = tag_size_m;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x0 = c * tagPitch();
      const double y0 = r * tagPitch();
      p_T.emplace_back(x0, y0 + s, 0.0);      // bottom-left
      p_T.emplace_back(x0 + s, y0 + s, 0.0);  // bottom-right
      p_T.emplace_back(x0 + s, y0, 0.0);      // top-right
      p_T.emplace_back(x0, y0, 0.0);          // top-left
    }
  }
  return p_T;
}

std::string CalibrationTarget::describe() const {
  std::ostringstream out;
  if (type == TargetType::kChessboard) {
    out << "chessboard " << rows << "x" << cols << " inner corners, " << square_m << " m squares";
  } else {
    out << "aprilgrid " << rows << "x" << cols << " tag36h11 (ids " << first_id << ".."
        << first_id + rows * cols - 1 << "), " << tag_size_m << " m tags, spacing ratio "
        << spacing_ratio;
  }
  return out.str();
}

CalibrationTarget loadCalibrationTarget(const std::string& path) {
  return parseNode(yaml::loadFile(path));
}

CalibrationTarget parseCalibrationTarget(const std::string& yaml_text, const std::string& name) {
  return parseNode(yaml::loadString(yaml_text, name));
}

TargetTexture makeTargetTexture(const CalibrationTarget& target, double pixel_size_m,
                                double margin_m) {
  if (!(pixel_size_m > 0.0) || !(margin_m >= 0.0)) {
    throw Error("makeTargetTexture", "expected pixel_size_m > 0 and margin_m >= 0");
  }
  TargetTexture tex;
  tex.pixel_size_m = pixel_size_m;
  // Extent of the drawn pattern and the target origin inside it (both in metres).
  double pattern_w = 0.0, pattern_h = 0.0, origin_x = 0.0, origin_y = 0.0;
  if (target.type == TargetType::kChessboard) {
    pattern_w = (target.cols + 1) * target.square_m;
    pattern_h = (target.rows + 1) * target.square_m;
    origin_x = origin_y = target.square_m;
  } else {
    pattern_w = (target.cols - 1) * target.tagPitch() + target.tag_size_m;
    pattern_h = (target.rows - 1) * target.tagPitch() + target.tag_size_m;
  }
  // The size is checked in double before it becomes an int (no overflow on a huge target).
  const double width = std::round((pattern_w + 2.0 * margin_m) / pixel_size_m);
  const double height = std::round((pattern_h + 2.0 * margin_m) / pixel_size_m);
  if (!(width >= 1.0 && height >= 1.0 && width * height <= 4.0e8)) {
    throw Error("makeTargetTexture", "texture size out of range (check pixel_size_m)");
  }
  tex.width = static_cast<int>(width);
  tex.height = static_cast<int>(height);
  tex.gray.assign(static_cast<std::size_t>(tex.width) * tex.height, 255);
  tex.T_texture_target = Eigen::Isometry3d::Identity();
  tex.T_texture_target.translation() =
      Eigen::Vector3d(margin_m + origin_x, margin_m + origin_y, 0.0);

  if (target.type == TargetType::kChessboard) {
    for (int v = 0; v < tex.height; ++v) {
      for (int u = 0; u < tex.width; ++u) {
        const double x = (u + 0.5) * pixel_size_m - margin_m;
        const double y = (v + 0.5) * pixel_size_m - margin_m;
        if (x < 0.0 || y < 0.0 || x >= pattern_w || y >= pattern_h) continue;
        const int i = static_cast<int>(std::floor(y / target.square_m));
        const int j = static_cast<int>(std::floor(x / target.square_m));
        if ((i + j) % 2 == 0) tex.gray[static_cast<std::size_t>(v) * tex.width + u] = 0;
      }
    }
    return tex;
  }

  apriltag_family_t* family = tag36h11_create();
  const double bit = target.tag_size_m / kTagBorderBits;
  for (int r = 0; r < target.rows; ++r) {
    for (int c = 0; c < target.cols; ++c) {
      const int id = target.first_id + r * target.cols + c;
      image_u8_t* code = apriltag_to_image(family, id);
      // The code image includes the 1-bit white border; its (1,1) bit is the black border's corner.
      const double x0 = margin_m + c * target.tagPitch() - bit;
      const double y0 = margin_m + r * target.tagPitch() - bit;
      const int u_begin = std::max(0, static_cast<int>(std::floor(x0 / pixel_size_m)));
      const int v_begin = std::max(0, static_cast<int>(std::floor(y0 / pixel_size_m)));
      const int u_end = std::min(
          tex.width, static_cast<int>(std::ceil((x0 + kTagTotalBits * bit) / pixel_size_m)));
      const int v_end = std::min(
          tex.height, static_cast<int>(std::ceil((y0 + kTagTotalBits * bit) / pixel_size_m)));
      for (int v = v_begin; v < v_end; ++v) {
        for (int u = u_begin; u < u_end; ++u) {
          const int bx = static_cast<int>(std::floor(((u + 0.5) * pixel_size_m - x0) / bit));
          const int by = static_cast<int>(std::floor(((v + 0.5) * pixel_size_m - y0) / bit));
          if (bx < 1 || by < 1 || bx >= kTagTotalBits - 1 || by >= kTagTotalBits - 1) continue;
          tex.gray[static_cast<std::size_t>(v) * tex.width + u] = code->buf[by * code->stride + bx];
        }
      }
      // libapriltag 3.3 does not export image_u8_destroy; it is these two frees.
      std::free(code->buf);
      std::free(code);
    }
  }
  tag36h11_destroy(family);
  return tex;
}

}  // namespace samfov
