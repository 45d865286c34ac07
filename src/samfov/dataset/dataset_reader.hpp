#pragma once
/// @file
/// Reads a dataset folder in the ASL/EuRoC layout (dataset_types.hpp, datasets/README.md),
/// whoever wrote it. Whatever is wrong with one row, one file or an optional folder is handled
/// and reported as a DatasetIssue with a named reason, never an exception: the row is skipped
/// (or, for out-of-order rows, sorted into place) and the rest is read. Only a missing dataset
/// folder, or a missing or headerless first camera's data.csv, throws samfov::Error.

#include <optional>
#include <string>
#include <vector>

#include "samfov/dataset/dataset_types.hpp"

namespace samfov::dataset {

enum class IssueReason {
  kMissingFolder,       // an optional folder (cam1/, joints/, groundtruth/) is absent
  kMissingCsv,          // the folder is there, its data.csv is not (or cannot be opened)
  kBadHeader,           // an optional file's header lacks a required column
  kUnparsableRow,       // wrong cell count, a non-integer timestamp, a non-number
  kInvalidValue,        // a ground-truth quaternion whose norm is not 1 within 1e-3
  kUnsortedTimestamp,   // a timestamp below the previous row's: sorted into place, kept
  kDuplicateTimestamp,  // a timestamp equal to an earlier row's: the later row is skipped
  kMissingImage,        // a data.csv row whose data/<filename> does not exist
  kEmptyImage,          // loadFrameImage: 0 bytes
  kTruncatedImage,      // loadFrameImage: a PNG without IEND, a JPEG without EOI
  kUnreadableImage,     // loadFrameImage: cannot be opened or decoded
  kMissingSensorYaml,   // a camera without sensor.yaml (its frames are still read)
  kInvalidSensorYaml,   // sensor.yaml that does not parse as a pinhole radtan camera
};
const char* toString(IssueReason reason);  // "missing_folder", "unsorted_timestamp", ...

/// Something of the dataset that was not read as it stands.
struct DatasetIssue {
  IssueReason reason = IssueReason::kUnparsableRow;
  std::string file;     // the file or folder
  int line = 0;         // 1-based line in `file`; 0 for a whole file or folder
  std::string detail;   // one line: what was found and what was expected
  bool skipped = true;  // false: the item was used after a repair (sorted into place)
};

/// One camera folder.
struct CameraStream {
  std::string name;                    // the folder, e.g. "cam0"
  std::string dir;                     // <dataset>/<name>
  std::vector<Frame> frames;           // sorted by timestamp, unique timestamps
  std::optional<CameraSensor> sensor;  // from sensor.yaml (none: missing or invalid)
};

struct Dataset {
  std::string dir;
  std::vector<CameraStream> cameras;           // the cameras present, in the order asked for
  std::vector<JointSample> joints;             // sorted, unique timestamps; empty without joints/
  bool has_joint_rates = false;                // joints/data.csv has qd0..qd7
  bool has_imu = false;                        // ... and imu_roll, imu_pitch
  std::vector<GroundTruthSample> groundtruth;  // sorted, unique; empty without groundtruth/
  bool has_groundtruth = false;
  std::vector<DatasetIssue> issues;

  /// The camera of that name, or null.
  const CameraStream* camera(const std::string& name) const;
  /// Issues whose item was skipped (DatasetIssue::skipped).
  int skippedCount() const;
};

struct DatasetLoadOptions {
  /// Camera folders to read. The first is required (an Error without it); a missing other one
  /// is an issue (kMissingFolder).
  std::vector<std::string> cameras{"cam0", "cam1"};
  /// Skip (kMissingImage) rows whose image file does not exist. Decoding is left to
  /// loadFrameImage (frame_image.hpp), so loading a dataset stays cheap.
  bool check_image_files = true;
};

/// Reads the dataset at `dir`. Throws samfov::Error naming the path when `dir` is not a folder,
/// or the first camera's data.csv is missing or its header lacks `timestamp [ns]` or
/// `filename` (the file, the field and what was expected).
Dataset loadDataset(const std::string& dir, const DatasetLoadOptions& options = {});

}  // namespace samfov::dataset
