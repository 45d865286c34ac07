// A dataset folder (dataset::loadDataset). The input holds the files, in this order, separated
// by lines "====": cam0/data.csv, joints/data.csv, groundtruth/data.csv, cam0/sensor.yaml; a file
// past the last separator is absent. cam0/data/ has one empty image, 1000000000000000000.png.
// Each frame's image is then loaded (at most a few) and the joints interpolated at its time.
#include <array>
#include <filesystem>

#include "fuzz_util.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/dataset/joint_interpolation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path dir = samfov::fuzz::ScratchDir::path() / "dataset";
  static const std::array<const char*, 4> files = {"cam0/data.csv", "joints/data.csv",
                                                   "groundtruth/data.csv", "cam0/sensor.yaml"};
  fs::remove_all(dir);  // a file the input does not give must be missing
  fs::create_directories(dir / "cam0" / "data");
  samfov::fuzz::ScratchDir::write("dataset/cam0/data/1000000000000000000.png", "");
  const std::string text = samfov::fuzz::asString(data, size);
  const std::string separator = "\n====\n";
  std::size_t begin = 0;
  for (const char* file : files) {
    const std::size_t end = text.find(separator, begin);
    const std::string part = text.substr(begin, end == std::string::npos ? end : end - begin);
    fs::create_directories((dir / file).parent_path());
    samfov::fuzz::ScratchDir::write(std::string("dataset/") + file, part);
    if (end == std::string::npos) break;
    begin = end + separator.size();
  }
  return samfov::fuzz::guarded([&] {
    samfov::dataset::DatasetLoadOptions options;
    options.cameras = {"cam0"};
    const samfov::dataset::Dataset ds = samfov::dataset::loadDataset(dir.string(), options);
    int loaded = 0;
    for (const samfov::dataset::Frame& frame : ds.cameras.front().frames) {
      if (loaded++ < 3) samfov::dataset::issueOf(frame, samfov::dataset::loadFrameImage(frame));
      samfov::dataset::JointSample s;
      samfov::dataset::interpolateJoints(ds.joints, frame.timestamp_ns, &s);
    }
  });
}
