#include "samfov/render/image_files.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "samfov/core/error.hpp"

namespace samfov {
namespace {

void writeMat(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw Error(path, std::string("cannot write the PNG: ") + e.what());
  }
  if (!ok) throw Error(path, "cannot write the PNG (missing folder or no permission?)");
}

void checkSize(const std::string& path, int width, int height, std::size_t have,
               std::size_t per_pixel) {
  if (width <= 0 || height <= 0 || have != static_cast<std::size_t>(width) * height * per_pixel) {
    throw Error(path, "image buffer does not match its size");
  }
}

}  // namespace

void writePng8(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& data) {
  if (channels != 1 && channels != 3) throw Error(path, "expected 1 or 3 channels");
  checkSize(path, width, height, data.size(), channels);
  cv::Mat image(height, width, channels == 1 ? CV_8UC1 : CV_8UC3,
                const_cast<std::uint8_t*>(data.data()));
  if (channels == 3) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
    writeMat(path, bgr);
  } else {
    writeMat(path, image);
  }
}

void writePng16(const std::string& path, int width, int height,
                const std::vector<std::uint16_t>& data) {
  checkSize(path, width, height, data.size(), 1);
  writeMat(path, cv::Mat(height, width, CV_16UC1, const_cast<std::uint16_t*>(data.data())));
}

std::vector<std::uint16_t> depthMillimetres(const RenderResult& result) {
  std::vector<std::uint16_t> mm(result.depth_m.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const double d = result.depth_m[i];
    mm[i] = static_cast<std::uint16_t>(std::clamp(std::lround(d * 1000.0), 0L, 65535L));
  }
  return mm;
}

std::vector<std::uint8_t> labelColours(const RenderResult& result) {
  std::vector<std::uint8_t> rgb(3 * result.labels.size());
  for (std::size_t i = 0; i < result.labels.size(); ++i) {
    const std::uint16_t label = result.labels[i];
    std::uint8_t c[3] = {0, 0, 0};
    auto set = [&c](int r, int g, int b) {
      c[0] = static_cast<std::uint8_t>(r);
      c[1] = static_cast<std::uint8_t>(g);
      c[2] = static_cast<std::uint8_t>(b);
    };
    if (isTagLabel(label)) {
      const int id = tagIdOfLabel(label);
      const int hues[6][3] = {{230, 25, 75},  {60, 180, 75},  {0, 130, 200},
                              {145, 30, 180}, {255, 225, 25}, {240, 50, 230}};
      set(hues[id % 6][0], hues[id % 6][1], hues[id % 6][2]);
    } else {
      switch (label) {
        case kLabelFloor:
          set(90, 90, 90);
          break;
        case kLabelBox:
          set(200, 170, 120);
          break;
        case kLabelHole:
          set(20, 20, 120);
          break;
        case kLabelHoleRim:
          set(0, 230, 230);
          break;
        case kLabelArm:
          set(245, 130, 30);
          break;
        case kLabelPeg:
          set(255, 255, 255);
          break;
        case kLabelPlanarTarget:
          set(200, 200, 200);
          break;
        default:
          break;
      }
    }
    std::copy(c, c + 3, &rgb[3 * i]);
  }
  return rgb;
}

}  // namespace samfov
