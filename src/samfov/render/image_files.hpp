#pragma once
/// @file
/// PNG output of renders (OpenCV's imwrite behind a plain interface), and the conventions of the
/// ground-truth files: labels as 16-bit PNG of RenderLabel values, depth as 16-bit PNG in
/// millimetres (0 = no surface), plus a colour view of the labels for people.

#include <cstdint>
#include <string>
#include <vector>

#include "samfov/render/scene_renderer.hpp"

namespace samfov {

/// Writes an 8-bit PNG with 1 (grey) or 3 (RGB, in that order) channels, rows top first.
/// Throws samfov::Error naming the file if it cannot be written.
void writePng8(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& data);
/// Writes a 16-bit single-channel PNG.
void writePng16(const std::string& path, int width, int height,
                const std::vector<std::uint16_t>& data);

/// Depth in millimetres, rounded, clipped to 65535; 0 where nothing was hit.
std::vector<std::uint16_t> depthMillimetres(const RenderResult& result);
/// An RGB view of the labels: floor grey, box tan, hole dark blue, rim cyan, arm orange, peg
/// white, planar target light grey, tags one hue per id.
std::vector<std::uint8_t> labelColours(const RenderResult& result);

}  // namespace samfov
