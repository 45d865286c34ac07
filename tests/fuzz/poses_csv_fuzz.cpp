// A hand-eye poses CSV (image,tx,ty,tz,qx,qy,qz,qw) -> readPosesCsv, then matched to the images
// it names.
#include <vector>

#include "fuzz_util.hpp"
#include "samfov/calibration/robot_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("poses.csv", samfov::fuzz::asString(data, size));
    const std::vector<samfov::PosedImage> poses = samfov::readPosesCsv(path);
    std::vector<std::string> images;
    for (const samfov::PosedImage& p : poses) images.push_back("/images/" + p.image);
    samfov::matchPosesToImages(poses, images, path);
  });
}
