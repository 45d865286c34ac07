#pragma once
/// @file
/// Loading 8-bit grey images for detection, with errors that name the file (missing, empty,
/// truncated PNG/JPEG, undecodable). OpenCV stays out of this header.

#include <cstdint>
#include <string>
#include <vector>

#include "samfov/perception/apriltag_detector.hpp"

namespace samfov {

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride = width

  GrayImageView view() const { return {pixels.data(), width, height, width}; }
};

/// Loads any image OpenCV decodes and converts it to grey. Throws samfov::Error naming the file
/// when it is missing, empty, a PNG without its IEND chunk or a JPEG without its EOI marker
/// (truncated), or not decodable.
GrayImage loadGrayImage(const std::string& path);

/// Writes a grey image as PNG (tests and tools). Throws samfov::Error on failure.
void saveGrayImagePng(const std::string& path, const GrayImage& image);

}  // namespace samfov
