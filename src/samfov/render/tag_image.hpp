#pragma once
/// @file
/// AprilTag images from libapriltag's own families (private): one value per bit cell, including
/// the white quiet zone, exactly as apriltag_to_image lays them out.

#include <cstdint>
#include <string>
#include <vector>

namespace samfov::render_detail {

struct TagCells {
  int total_width = 0;              // cells per side of the image (with the quiet zone)
  int width_at_border = 0;          // cells per side of the black-border square (the tag's size_m)
  std::vector<std::uint8_t> cells;  // total_width^2, 0 black / 255 white, row-major, top first
};

/// Throws samfov::Error naming the family or the id if the family is unknown or the id is not
/// one of its codes.
TagCells tagCells(const std::string& family, int id);

/// Upsamples cells to `px_per_cell` texels per cell (nearest).
std::vector<std::uint8_t> upsampleCells(const TagCells& tag, int px_per_cell);

}  // namespace samfov::render_detail
