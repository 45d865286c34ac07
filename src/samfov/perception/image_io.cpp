#include "samfov/perception/image_io.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"

namespace samfov {
namespace {

bool startsWith(const std::vector<std::uint8_t>& bytes, std::initializer_list<std::uint8_t> magic) {
  if (bytes.size() < magic.size()) return false;
  return std::equal(magic.begin(), magic.end(), bytes.begin());
}

// The largest image loadGrayImage decodes: 32768 px a side and 2^28 pixels (256 MB grey). A small
// file can claim any size in its header (a decompression bomb); the header is read first.
constexpr std::uint32_t kMaxSide = 32768;
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 28;

std::uint32_t bigEndian(const std::vector<std::uint8_t>& b, std::size_t at, int bytes) {
  std::uint32_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | b[at + static_cast<std::size_t>(i)];
  return value;
}

// Width and height from a PNG's IHDR or a JPEG's first SOF marker; {0, 0} when not found.
std::pair<std::uint32_t, std::uint32_t> headerSize(const std::vector<std::uint8_t>& b, bool png) {
  if (png)
    return b.size() >= 24 ? std::make_pair(bigEndian(b, 16, 4), bigEndian(b, 20, 4))
                          : std::make_pair(0u, 0u);
  for (std::size_t i = 2; i + 9 < b.size();) {
    if (b[i] != 0xFF) return {0, 0};
    const std::uint8_t marker = b[i + 1];
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      return {bigEndian(b, i + 7, 2), bigEndian(b, i + 5, 2)};
    }
    i += 2 + bigEndian(b, i + 2, 2);
  }
  return {0, 0};
}

void checkHeaderSize(const std::vector<std::uint8_t>& bytes, bool png, const std::string& path) {
  const auto [w, h] = headerSize(bytes, png);
  if (w > kMaxSide || h > kMaxSide || std::uint64_t{w} * h > kMaxPixels) {
    throw Error(path, "image of " + std::to_string(w) + "x" + std::to_string(h) +
                          " px: too large (at most 32768 px a side and 2^28 pixels)");
  }
}

}  // namespace

GrayImage loadGrayImage(const std::string& path) {
  requireReadableFile(path, "image file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(path, "cannot open image file");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                                        std::istreambuf_iterator<char>());
  if (bytes.empty()) throw Error(path, "empty image file (0 bytes)");
  if (startsWith(bytes, {0x89, 'P', 'N', 'G'})) {
    // A complete PNG ends with the IEND chunk: length 0, "IEND", CRC AE 42 60 82.
    static const std::uint8_t kIend[] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    if (bytes.size() < 8 || !std::equal(std::begin(kIend), std::end(kIend), bytes.end() - 8)) {
      throw Error(path, "truncated PNG (no IEND chunk at the end)");
    }
    checkHeaderSize(bytes, true, path);
  } else if (startsWith(bytes, {0xFF, 0xD8})) {
    // A complete JPEG ends with the EOI marker FF D9 (allow a little trailing padding).
    bool found = false;
    const std::size_t start = bytes.size() > 64 ? bytes.size() - 64 : 0;
    for (std::size_t i = start; i + 1 < bytes.size(); ++i) {
      if (bytes[i] == 0xFF && bytes[i + 1] == 0xD9) found = true;
    }
    if (!found) throw Error(path, "truncated JPEG (no EOI marker FF D9 at the end)");
    checkHeaderSize(bytes, false, path);
  }
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty() || decoded.cols <= 0 || decoded.rows <= 0) {
    throw Error(path, "not a decodable image");
  }
  if (decoded.depth() != CV_8U) {
    cv::Mat converted;
    decoded.convertTo(converted, CV_8U, decoded.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    decoded = converted;
  }
  GrayImage out;
  out.width = decoded.cols;
  out.height = decoded.rows;
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height);
  for (int r = 0; r < out.height; ++r) {
    std::copy_n(decoded.ptr<std::uint8_t>(r), out.width,
                out.pixels.begin() + static_cast<std::ptrdiff_t>(r) * out.width);
  }
  return out;
}

void saveGrayImagePng(const std::string& path, const GrayImage& image) {
  const cv::Mat m(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.pixels.data()));
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path, "cannot write PNG");
}

}  // namespace samfov
