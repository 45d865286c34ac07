#include "samfov/eval/sequence_output.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"

namespace samfov::eval {
namespace {

/// 9 significant digits; empty for NaN (a frame without the value).
std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ";") + s;
  return out;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::ofstream openOut(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(path, "cannot write");
  return out;
}

/// A cell as a number: empty is NaN; anything else must parse whole.
double cellNumber(const csv::Table& t, std::size_t row, std::size_t col) {
  const std::string& cell = t.rows[row][col];
  if (cell.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0')
    throw Error(t.file + ":" + std::to_string(t.line_numbers[row]),
                "column '" + t.header[col] + "': expected a number, got '" + cell + "'");
  return v;
}

}  // namespace

const std::vector<std::string>& frameColumns() {
  static const std::vector<std::string> columns{"timestamp [ns]",
                                                "camera",
                                                "n_tags",
                                                "tag_ids",
                                                "box_measured",
                                                "box_x [m]",
                                                "box_y [m]",
                                                "box_z [m]",
                                                "box_qw",
                                                "box_qx",
                                                "box_qy",
                                                "box_qz",
                                                "box_error [m]",
                                                "box_error [deg]",
                                                "box_measured_error [m]",
                                                "hole_status",
                                                "hole_x [m]",
                                                "hole_y [m]",
                                                "hole_z [m]",
                                                "hole_error [m]",
                                                "hole_measured_error [m]",
                                                "targets_from",
                                                "features_in_frame",
                                                "features_occluded",
                                                "hole_occluded",
                                                "occluded_by",
                                                "yaw [deg]",
                                                "fov_score",
                                                "fov_best_yaw [deg]",
                                                "fov_best_score",
                                                "better_yaw",
                                                "decode [ms]",
                                                "detect [ms]",
                                                "box [ms]",
                                                "hole [ms]",
                                                "track [ms]",
                                                "occlusion [ms]",
                                                "fov [ms]"};
  return columns;
}

void writeSequence(const std::string& dir, const SequenceResult& result) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir, "cannot create the folder: " + ec.message());

  std::ofstream frames = openOut(dir + "/frames.csv");
  frames << "#";
  for (std::size_t i = 0; i < frameColumns().size(); ++i)
    frames << (i ? "," : "") << frameColumns()[i];
  frames << "\n";
  for (const FrameRow& r : result.rows) {
    std::vector<std::string> ids;
    for (int id : r.tag_ids) ids.push_back(std::to_string(id));
    const Eigen::Quaterniond q(r.T_W_O.linear());
    const auto box = [&](double v) { return r.box_tracked ? num(v) : std::string(); };
    const auto hole = [&](double v) { return r.hole_tracked ? num(v) : std::string(); };
    const std::vector<std::string> cells{std::to_string(r.timestamp_ns),
                                         r.camera,
                                         std::to_string(r.n_tags),
                                         joined(ids),
                                         r.box_measured ? "1" : "0",
                                         box(r.T_W_O.translation().x()),
                                         box(r.T_W_O.translation().y()),
                                         box(r.T_W_O.translation().z()),
                                         box(q.w()),
                                         box(q.x()),
                                         box(q.y()),
                                         box(q.z()),
                                         num(r.box_error_m),
                                         num(r.box_error_deg),
                                         num(r.box_measured_error_m),
                                         r.hole_status,
                                         hole(r.p_W_H.x()),
                                         hole(r.p_W_H.y()),
                                         hole(r.p_W_H.z()),
                                         num(r.hole_error_m),
                                         num(r.hole_measured_error_m),
                                         r.targets_from,
                                         std::to_string(r.features_in_frame),
                                         std::to_string(r.features_occluded),
                                         r.hole_occluded ? "1" : "0",
                                         joined(r.occluders),
                                         num(r.yaw_deg),
                                         num(r.fov_score),
                                         num(r.fov_best_yaw_deg),
                                         num(r.fov_best_score),
                                         r.better_yaw ? "1" : "0",
                                         num(r.ms.decode),
                                         num(r.ms.detect),
                                         num(r.ms.box),
                                         num(r.ms.hole),
                                         num(r.ms.track),
                                         num(r.ms.occlusion),
                                         num(r.ms.fov)};
    for (std::size_t i = 0; i < cells.size(); ++i) frames << (i ? "," : "") << cells[i];
    frames << "\n";
  }

  std::ofstream tags = openOut(dir + "/tags.csv");
  tags << "#timestamp [ns],camera,id,margin,u0 [px],v0 [px],u1 [px],v1 [px],u2 [px],v2 [px],"
          "u3 [px],v3 [px]\n";
  for (const FrameRow& r : result.rows)
    for (const TagRow& t : r.tags) {
      tags << r.timestamp_ns << "," << r.camera << "," << t.id << "," << num(t.margin);
      for (const Eigen::Vector2d& c : t.corners) tags << "," << num(c.x()) << "," << num(c.y());
      tags << "\n";
    }

  std::ofstream features = openOut(dir + "/features.csv");
  features << "#timestamp [ns],camera,feature,in_frame,occluded,occluded_by,u [px],v [px]\n";
  for (const FrameRow& r : result.rows)
    for (const FeatureRow& f : r.features)
      features << r.timestamp_ns << "," << r.camera << "," << f.name << "," << f.in_frame << ","
               << f.occluded << "," << f.occluded_by << "," << num(f.pixel.x()) << ","
               << num(f.pixel.y()) << "\n";

  nlohmann::ordered_json j;
  j["name"] = result.name;
  j["dataset"] = result.dir;
  j["frames_total"] = result.frames_total;
  j["frames_evaluated"] = result.rows.size();
  j["frames_skipped"] = result.frames_skipped;
  j["has_groundtruth"] = result.has_groundtruth;
  j["skipped"] = nlohmann::ordered_json::array();
  for (const Skipped& s : result.skipped)
    j["skipped"].push_back({{"file", s.file},
                            {"line", s.line},
                            {"reason", s.reason},
                            {"detail", s.detail},
                            {"frame", s.frame}});
  j["timing"] = {{"wall_s", result.wall_s}};
  std::ofstream json = openOut(dir + "/sequence.json");
  json << j.dump(2) << "\n";
  if (!frames || !tags || !features || !json) throw Error(dir, "write failed");
}

SequenceResult readSequence(const std::string& dir) {
  SequenceResult result;
  const std::string json_path = dir + "/sequence.json";
  requireReadableFile(json_path, "sequence.json (not a sequence folder of samfov eval?)");
  std::ifstream in(json_path);
  if (!in) throw Error(json_path, "cannot open (not a sequence folder of samfov eval)");
  nlohmann::json j;
  try {
    in >> j;
    result.name = j.at("name").get<std::string>();
    result.dir = j.at("dataset").get<std::string>();
    result.frames_total = j.at("frames_total").get<int>();
    result.frames_skipped = j.at("frames_skipped").get<int>();
    result.has_groundtruth = j.at("has_groundtruth").get<bool>();
    for (const auto& s : j.at("skipped"))
      result.skipped.push_back({s.at("file").get<std::string>(), s.at("line").get<int>(),
                                s.at("reason").get<std::string>(),
                                s.at("detail").get<std::string>(), s.at("frame").get<bool>()});
    result.wall_s = j.at("timing").at("wall_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(json_path, std::string("malformed: ") + e.what());
  }

  const csv::Table t = csv::readFile(dir + "/frames.csv");
  std::vector<std::size_t> col;
  for (const std::string& name : frameColumns()) col.push_back(t.column(name));
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto cell = [&](int c) -> const std::string& { return t.rows[i][col[c]]; };
    const auto number = [&](int c) { return cellNumber(t, i, col[c]); };
    FrameRow r;
    r.timestamp_ns = static_cast<std::int64_t>(std::llround(number(0)));
    r.camera = cell(1);
    r.n_tags = static_cast<int>(number(2));
    for (const std::string& id : split(cell(3))) r.tag_ids.push_back(std::atoi(id.c_str()));
    r.box_measured = cell(4) == "1";
    r.box_tracked = !cell(5).empty();
    if (r.box_tracked) {
      r.T_W_O.translation() = Eigen::Vector3d(number(5), number(6), number(7));
      r.T_W_O.linear() = Eigen::Quaterniond(number(8), number(9), number(10), number(11))
                             .normalized()
                             .toRotationMatrix();
    }
    r.box_error_m = number(12);
    r.box_error_deg = number(13);
    r.box_measured_error_m = number(14);
    r.hole_status = cell(15);
    r.hole_measured = r.hole_status == "found";
    r.hole_tracked = !cell(16).empty();
    if (r.hole_tracked) r.p_W_H = Eigen::Vector3d(number(16), number(17), number(18));
    r.hole_error_m = number(19);
    r.hole_measured_error_m = number(20);
    r.targets_from = cell(21);
    r.features_in_frame = static_cast<int>(number(22));
    r.features_occluded = static_cast<int>(number(23));
    r.hole_occluded = cell(24) == "1";
    r.occluders = split(cell(25));
    r.yaw_deg = number(26);
    r.fov_score = number(27);
    r.fov_best_yaw_deg = number(28);
    r.fov_best_score = number(29);
    r.better_yaw = cell(30) == "1";
    r.ms = {number(31), number(32), number(33), number(34), number(35), number(36), number(37)};
    result.rows.push_back(std::move(r));
  }
  return result;
}

}  // namespace samfov::eval
