#include "samfov/render/tag_image.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <cstdlib>
#include <memory>

#include "samfov/core/error.hpp"

namespace samfov::render_detail {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

}  // namespace

TagCells tagCells(const std::string& family, int id) {
  const FamilyEntry* entry = nullptr;
  for (const FamilyEntry& e : kFamilies) {
    if (family == e.name) entry = &e;
  }
  if (entry == nullptr) {
    throw Error("render: tag family '" + family + "'",
                "unknown (expected tag16h5, tag25h9, tag36h10, tag36h11, tagCircle21h7, "
                "tagCircle49h12, tagCustom48h12, tagStandard41h12 or tagStandard52h13)");
  }
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> fam(entry->create(),
                                                                       entry->destroy);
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
