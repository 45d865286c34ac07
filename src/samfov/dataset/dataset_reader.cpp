#include "samfov/dataset/dataset_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <utility>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/dataset/sensor_yaml.hpp"

namespace samfov::dataset {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A CSV file read line by line, without judging the rows (the reader reports bad ones).
struct RawCsv {
  std::string file;
  std::vector<std::string> header;  // '#' stripped from the first cell
  int header_line = 0;
  struct Row {
    int line = 0;
    std::vector<std::string> cells;
  };
  std::vector<Row> rows;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

/// Empty when read; otherwise why the file cannot be read (core/input_file.hpp).
std::string readRawCsv(const fs::path& path, RawCsv* csv) {
  const std::string unreadable = unreadableFileReason(path.string());
  if (!unreadable.empty()) return unreadable;
  std::ifstream in(path);
  if (!in) return "cannot open";
  csv->file = path.string();
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (trim(line).empty()) continue;
    std::vector<std::string> cells = splitCells(line);
    if (csv->header.empty() && csv->header_line == 0) {
      if (!cells[0].empty() && cells[0][0] == '#') cells[0] = trim(cells[0].substr(1));
      csv->header = std::move(cells);
      csv->header_line = number;
    } else {
      csv->rows.push_back({number, std::move(cells)});
    }
  }
  return "";
}

/// Index of the first of `names` in the header, or -1.
int findColumn(const RawCsv& csv, std::initializer_list<std::string> names) {
  for (const std::string& name : names) {
    const auto it = std::find(csv.header.begin(), csv.header.end(), name);
    if (it != csv.header.end()) return static_cast<int>(it - csv.header.begin());
  }
  return -1;
}

bool parseInt64(const std::string& text, std::int64_t* value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

/// A finite number; an empty cell gives NaN when `allow_empty`.
bool parseDouble(const std::string& text, bool allow_empty, double* value) {
  if (text.empty()) {
    *value = kNaN;
    return allow_empty;
  }
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*value);
}

class Reporter {
 public:
  explicit Reporter(std::vector<DatasetIssue>& issues) : issues_(issues) {}
  void add(IssueReason reason, const std::string& file, int line, const std::string& detail,
           bool skipped = true) {
    issues_.push_back({reason, file, line, detail, skipped});
  }

 private:
  std::vector<DatasetIssue>& issues_;
};

/// Sorts rows by timestamp (stable), reporting each row that came after a later one, and drops
/// the later of two rows with the same timestamp.
template <typename T>
void sortAndDedupe(std::vector<std::pair<T, int>>& items, const std::string& file,
                   Reporter& report) {
  std::int64_t latest = std::numeric_limits<std::int64_t>::min();
  for (const auto& [item, line] : items) {
    if (item.timestamp_ns < latest) {
      report.add(IssueReason::kUnsortedTimestamp, file, line,
                 "timestamp " + std::to_string(item.timestamp_ns) +
                     " ns is below an earlier row's " + std::to_string(latest) +
                     " ns; sorted into place",
                 false);
    }
    latest = std::max(latest, item.timestamp_ns);
  }
  std::stable_sort(items.begin(), items.end(), [](const auto& a, const auto& b) {
    return a.first.timestamp_ns < b.first.timestamp_ns;
  });
  std::vector<std::pair<T, int>> unique;
  for (auto& entry : items) {
    if (!unique.empty() && unique.back().first.timestamp_ns == entry.first.timestamp_ns) {
      report.add(IssueReason::kDuplicateTimestamp, file, entry.second,
                 "timestamp " + std::to_string(entry.first.timestamp_ns) + " ns repeats line " +
                     std::to_string(unique.back().second) + "; skipped");
      continue;
    }
    unique.push_back(std::move(entry));
  }
  items = std::move(unique);
}

std::string cellCountDetail(const RawCsv& csv, const RawCsv::Row& row) {
  return "expected " + std::to_string(csv.header.size()) + " cells (the header's), got " +
         std::to_string(row.cells.size());
}

/// Reads one camera folder; throws for the required camera, reports for the others.
bool readCamera(const fs::path& root, const std::string& name, bool required,
                const DatasetLoadOptions& options, Reporter& report, CameraStream* stream) {
  const fs::path dir = root / name;
  const fs::path csv_path = dir / "data.csv";
  if (!isDirectory(dir.string())) {
    if (required) {
      throw Error(csv_path.string(), "missing: expected the camera folder '" + name +
                                         "' with data.csv (#timestamp [ns],filename)");
    }
    report.add(IssueReason::kMissingFolder, dir.string(), 0,
               "no folder '" + name + "': the camera is not in the dataset");
    return false;
  }
  RawCsv csv;
  if (const std::string why = readRawCsv(csv_path, &csv); !why.empty()) {
    if (required) {
      throw Error(csv_path.string(),
                  "cannot read data.csv: " + why + " (expected #timestamp [ns],filename)");
    }
    report.add(IssueReason::kMissingCsv, csv_path.string(), 0, "cannot read data.csv: " + why);
    return false;
  }
  const int t_col = findColumn(csv, {kTimestampColumn});
  const int f_col = findColumn(csv, {kFilenameColumn});
  if (t_col < 0 || f_col < 0) {
    const std::string field = t_col < 0 ? "timestamp [ns]" : "filename";
    const std::string what = csv.header.empty() ? "an empty file" : "no column '" + field + "'";
    if (required) {
      throw Error(csv_path.string(), "header: " + what + "; expected '#timestamp [ns],filename'");
    }
    report.add(IssueReason::kBadHeader, csv_path.string(), csv.header_line,
               what + "; expected '#timestamp [ns],filename'");
    return false;
  }
  stream->name = name;
  stream->dir = dir.string();
  std::vector<std::pair<Frame, int>> frames;
  for (const RawCsv::Row& row : csv.rows) {
    if (row.cells.size() != csv.header.size()) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line, cellCountDetail(csv, row));
      continue;
    }
    Frame f;
    f.line = row.line;
    const std::string& t_text = row.cells[static_cast<std::size_t>(t_col)];
    if (!parseInt64(t_text, &f.timestamp_ns)) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line,
                 "timestamp '" + t_text + "': expected an integer in ns");
      continue;
    }
    f.filename = row.cells[static_cast<std::size_t>(f_col)];
    if (f.filename.empty()) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line, "empty filename");
      continue;
    }
    f.path = (dir / "data" / f.filename).string();
    if (options.check_image_files && !unreadableFileReason(f.path).empty()) {
      report.add(
          IssueReason::kMissingImage, f.path, 0,
          "listed on line " + std::to_string(row.line) + " of " + csv.file + " but not found");
      continue;
    }
    frames.emplace_back(std::move(f), row.line);
  }
  sortAndDedupe(frames, csv.file, report);
  for (auto& [frame, line] : frames) stream->frames.push_back(std::move(frame));

  const fs::path sensor_path = dir / "sensor.yaml";
  if (!unreadableFileReason(sensor_path.string()).empty()) {
    report.add(IssueReason::kMissingSensorYaml, sensor_path.string(), 0,
               "no sensor.yaml: the camera's intrinsics and extrinsics are unknown");
  } else {
    try {
      stream->sensor = readSensorYaml(sensor_path.string(), name);
    } catch (const Error& e) {
      report.add(IssueReason::kInvalidSensorYaml, sensor_path.string(), 0, e.what());
    }
  }
  return true;
}

/// <root>/<folder>/data.csv of an optional stream; false (reported) when absent.
bool readOptionalCsv(const fs::path& root, const std::string& folder, const std::string& without,
                     Reporter& report, RawCsv* csv) {
  const fs::path dir = root / folder;
  if (!isDirectory(dir.string())) {
    report.add(IssueReason::kMissingFolder, dir.string(), 0, "no " + folder + "/: " + without);
    return false;
  }
  if (const std::string why = readRawCsv(dir / "data.csv", csv); !why.empty()) {
    report.add(IssueReason::kMissingCsv, (dir / "data.csv").string(), 0,
               "cannot read data.csv: " + why);
    return false;
  }
  return true;
}

void readJoints(const fs::path& root, Reporter& report, Dataset* out) {
  RawCsv csv;
  if (!readOptionalCsv(root, "joints", "no joint states", report, &csv)) return;
  const int t_col = findColumn(csv, {kTimestampColumn});
  int q_col[kDof], qd_col[kDof];
  bool have_q = t_col >= 0, have_qd = true;
  std::string missing = t_col < 0 ? std::string(kTimestampColumn) : "";
  for (int i = 0; i < kDof; ++i) {
    const std::string q = "q" + std::to_string(i), qd = "qd" + std::to_string(i);
    q_col[i] = findColumn(csv, {jointAngleColumn(i), q});
    qd_col[i] = findColumn(csv, {jointRateColumn(i), qd});
    if (q_col[i] < 0) {
      if (missing.empty()) missing = jointAngleColumn(i);
      have_q = false;
    }
    have_qd = have_qd && qd_col[i] >= 0;
  }
  if (!have_q) {
    report.add(IssueReason::kBadHeader, csv.file, csv.header_line,
               "no column '" + missing + "'; expected #timestamp [ns], q0 [rad]..q7 [rad]");
    return;
  }
  const int roll_col = findColumn(csv, {"imu_roll [rad]", "imu_roll"});
  const int pitch_col = findColumn(csv, {"imu_pitch [rad]", "imu_pitch"});
  out->has_joint_rates = have_qd;
  out->has_imu = roll_col >= 0 && pitch_col >= 0;
  std::vector<std::pair<JointSample, int>> samples;
  for (const RawCsv::Row& row : csv.rows) {
    if (row.cells.size() != csv.header.size()) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line, cellCountDetail(csv, row));
      continue;
    }
    JointSample s;
    const auto cellOf = [&](int col) -> const std::string& {
      return row.cells[static_cast<std::size_t>(col)];
    };
    std::string bad;
    if (!parseInt64(cellOf(t_col), &s.timestamp_ns)) bad = kTimestampColumn;
    for (int i = 0; i < kDof && bad.empty(); ++i) {
      if (!parseDouble(cellOf(q_col[i]), false, &s.q[i])) bad = csv.header[q_col[i]];
      if (!have_qd) {
        s.qd[i] = kNaN;
      } else if (bad.empty() && !parseDouble(cellOf(qd_col[i]), false, &s.qd[i])) {
        bad = csv.header[qd_col[i]];
      }
    }
    if (bad.empty() && out->has_imu &&
        (!parseDouble(cellOf(roll_col), true, &s.imu_roll) ||
         !parseDouble(cellOf(pitch_col), true, &s.imu_pitch))) {
      bad = "imu_roll/imu_pitch";
    }
    if (!bad.empty()) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line,
                 "column '" + bad + "': expected " +
                     (bad == kTimestampColumn ? "an integer in ns" : "a finite number"));
      continue;
    }
    samples.emplace_back(s, row.line);
  }
  sortAndDedupe(samples, csv.file, report);
  for (const auto& [s, line] : samples) out->joints.push_back(s);
}

/// Parses the 7 pose cells of `cols`; false (with the column) on a bad cell. All-empty cells
/// give `*present = false`.
bool parsePose(const RawCsv& csv, const RawCsv::Row& row, const std::array<int, 7>& cols,
               bool optional, Eigen::Isometry3d* T, bool* present, std::string* bad) {
  double v[7];
  int empty = 0;
  for (int i = 0; i < 7; ++i) {
    const std::string& text = row.cells[static_cast<std::size_t>(cols[i])];
    empty += text.empty() ? 1 : 0;
    if (!parseDouble(text, optional, &v[i])) {
      *bad = "column '" + csv.header[cols[i]] + "': expected a finite number, got '" + text + "'";
      return false;
    }
  }
  *present = empty == 0;
  if (empty == 7) return true;
  if (empty != 0) {
    *bad = "columns '" + csv.header[cols[0]] + "'..: some cells empty, expected all 7 or none";
    return false;
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    *bad = "quaternion '" + csv.header[cols[3]] + "'..: norm " + std::to_string(q.norm()) +
           ", expected 1 within 1e-3";
    return false;
  }
  T->setIdentity();
  T->linear() = q.normalized().toRotationMatrix();
  T->translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

/// The 7 columns of a pose prefix (quaternion columns with or without " []"); false if absent.
bool poseColumnIndices(const RawCsv& csv, const std::string& prefix, std::array<int, 7>* cols,
                       std::string* missing) {
  const std::array<std::string, 7> names = poseColumns(prefix);
  for (int i = 0; i < 7; ++i) {
    const std::string bare = names[i].substr(0, names[i].find(' '));
    (*cols)[i] = findColumn(csv, {names[i], bare, bare + " []"});
    if ((*cols)[i] < 0) {
      *missing = names[i];
      return false;
    }
  }
  return true;
}

void readGroundTruth(const fs::path& root, const std::vector<CameraStream>& cameras,
                     Reporter& report, Dataset* out) {
  RawCsv csv;
  if (!readOptionalCsv(root, "groundtruth", "no true poses, errors cannot be computed", report,
                       &csv)) {
    return;
  }
  const int t_col = findColumn(csv, {kTimestampColumn});
  std::array<int, 7> box_cols{}, hole_cols{};
  std::string missing = kTimestampColumn;
  if (t_col < 0 || !poseColumnIndices(csv, "box", &box_cols, &missing) ||
      !poseColumnIndices(csv, "hole", &hole_cols, &missing)) {
    report.add(IssueReason::kBadHeader, csv.file, csv.header_line,
               "no column '" + missing + "'; expected #timestamp [ns], box_x [m]..box_qz, " +
                   "hole_x [m]..hole_qz");
    return;
  }
  std::vector<std::pair<std::string, std::array<int, 7>>> camera_cols;
  for (const CameraStream& cam : cameras) {
    std::array<int, 7> cols{};
    std::string ignored;
    if (poseColumnIndices(csv, cam.name, &cols, &ignored)) camera_cols.emplace_back(cam.name, cols);
  }
  const int roll_col = findColumn(csv, {"platform_roll [rad]", "platform_roll"});
  const int pitch_col = findColumn(csv, {"platform_pitch [rad]", "platform_pitch"});
  out->has_groundtruth = true;
  std::vector<std::pair<GroundTruthSample, int>> samples;
  for (const RawCsv::Row& row : csv.rows) {
    if (row.cells.size() != csv.header.size()) {
      report.add(IssueReason::kUnparsableRow, csv.file, row.line, cellCountDetail(csv, row));
      continue;
    }
    GroundTruthSample s;
    std::string bad;
    bool present = false;
    bool ok = parseInt64(row.cells[static_cast<std::size_t>(t_col)], &s.timestamp_ns);
    if (!ok) bad = "timestamp '" + row.cells[static_cast<std::size_t>(t_col)] + "': expected ns";
    ok = ok && parsePose(csv, row, box_cols, false, &s.T_W_O, &present, &bad);
    ok = ok && parsePose(csv, row, hole_cols, false, &s.T_W_H, &present, &bad);
    for (const auto& [name, cols] : camera_cols) {
      Eigen::Isometry3d T;
      ok = ok && parsePose(csv, row, cols, true, &T, &present, &bad);
      if (ok && present) s.T_W_C[name] = T;
    }
    if (ok && roll_col >= 0 && pitch_col >= 0) {
      ok = parseDouble(row.cells[static_cast<std::size_t>(roll_col)], true, &s.platform_roll) &&
           parseDouble(row.cells[static_cast<std::size_t>(pitch_col)], true, &s.platform_pitch);
      if (!ok) bad = "platform_roll/platform_pitch: expected a finite number or empty";
    }
    if (!ok) {
      const bool quaternion = bad.rfind("quaternion", 0) == 0;
      report.add(quaternion ? IssueReason::kInvalidValue : IssueReason::kUnparsableRow, csv.file,
                 row.line, bad);
      continue;
    }
    samples.emplace_back(s, row.line);
  }
  sortAndDedupe(samples, csv.file, report);
  for (const auto& [s, line] : samples) out->groundtruth.push_back(s);
}

}  // namespace

const char* toString(IssueReason reason) {
  switch (reason) {
    case IssueReason::kMissingFolder:
      return "missing_folder";
    case IssueReason::kMissingCsv:
      return "missing_csv";
    case IssueReason::kBadHeader:
      return "bad_header";
    case IssueReason::kUnparsableRow:
      return "unparsable_row";
    case IssueReason::kInvalidValue:
      return "invalid_value";
    case IssueReason::kUnsortedTimestamp:
      return "unsorted_timestamp";
    case IssueReason::kDuplicateTimestamp:
      return "duplicate_timestamp";
    case IssueReason::kMissingImage:
      return "missing_image";
    case IssueReason::kEmptyImage:
      return "empty_image";
    case IssueReason::kTruncatedImage:
      return "truncated_image";
    case IssueReason::kUnreadableImage:
      return "unreadable_image";
    case IssueReason::kMissingSensorYaml:
      return "missing_sensor_yaml";
    case IssueReason::kInvalidSensorYaml:
      return "invalid_sensor_yaml";
  }
  return "unknown";
}

const CameraStream* Dataset::camera(const std::string& name) const {
  for (const CameraStream& c : cameras) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

int Dataset::skippedCount() const {
  return static_cast<int>(
      std::count_if(issues.begin(), issues.end(), [](const DatasetIssue& i) { return i.skipped; }));
}

Dataset loadDataset(const std::string& dir, const DatasetLoadOptions& options) {
  if (!isDirectory(dir)) throw Error(dir, "not a folder: expected a dataset folder");
  if (options.cameras.empty()) throw Error(dir, "no camera folders asked for");
  Dataset out;
  out.dir = dir;
  Reporter report(out.issues);
  for (std::size_t i = 0; i < options.cameras.size(); ++i) {
    CameraStream stream;
    if (readCamera(dir, options.cameras[i], i == 0, options, report, &stream)) {
      out.cameras.push_back(std::move(stream));
    }
  }
  readJoints(dir, report, &out);
  readGroundTruth(dir, out.cameras, report, &out);
  return out;
}

}  // namespace samfov::dataset
