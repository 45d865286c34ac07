#include "samfov/render/tag_image.hpp"

#include <apriltag/apriltag.h>

#include <cstdlib>
#include <memory>

#include "samfov/core/error.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/apriltag_family.hpp"

namespace samfov::render_detail {
TagCells tagCells(const std::string& family, int id) {
  const AprilTagFamilyPtr fam = createAprilTagFamily(family);
  if (!fam) {
    std::string names;
    for (const std::string& name : supportedAprilTagFamilies()) {
      names += (names.empty() ? "" : ", ") + name;
    }
    throw Error("render: tag family '" + family + "'", "unknown (expected one of " + names + ")");
  }
  if (id < 0 || static_cast<std::uint32_t>(id) >= fam->ncodes) {
    throw Error("render: tag family '" + family + "': id " + std::to_string(id),
                "expected 0.." + std::to_string(fam->ncodes - 1));
  }
  // image_u8_destroy lives in libapriltag-utils; the image is two calloc'ed blocks.
  auto free_image = [](image_u8_t* im) {
    if (im != nullptr) std::free(im->buf);
    std::free(im);
  };
  std::unique_ptr<image_u8_t, decltype(free_image)> image(apriltag_to_image(fam.get(), id),
                                                          free_image);
  TagCells tag;
  tag.total_width = fam->total_width;
  tag.width_at_border = fam->width_at_border;
  tag.cells.resize(static_cast<std::size_t>(tag.total_width) * tag.total_width);
  for (int r = 0; r < tag.total_width; ++r) {
    for (int c = 0; c < tag.total_width; ++c) {
      tag.cells[static_cast<std::size_t>(r) * tag.total_width + c] =
          image->buf[static_cast<std::size_t>(r) * image->stride + c] > 127 ? 255 : 0;
    }
  }
  return tag;
}

std::vector<std::uint8_t> upsampleCells(const TagCells& tag, int px_per_cell) {
  const int n = tag.total_width * px_per_cell;
  std::vector<std::uint8_t> texels(static_cast<std::size_t>(n) * n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      texels[static_cast<std::size_t>(r) * n + c] =
          tag.cells[static_cast<std::size_t>(r / px_per_cell) * tag.total_width + c / px_per_cell];
    }
  }
  return texels;
}

}  // namespace samfov::render_detail
