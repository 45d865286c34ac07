#include "samfov/eval/campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "samfov/core/error.hpp"

namespace samfov::eval {
namespace {

using Json = nlohmann::ordered_json;

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json toJson(const Stats& s) {
  return {{"n", s.n}, {"median", num(s.median)}, {"p95", num(s.p95)}, {"max", num(s.max)}};
}

double fraction(int part, int whole) {
  return whole > 0 ? static_cast<double>(part) / whole : kNaN;
}

/// The frames of one camera (in one sequence or pooled over a campaign), and the time they
/// stand for (the camera's median frame interval per frame, per sequence).
struct Group {
  std::vector<const FrameRow*> rows;
  std::vector<double> frame_period_s;  // per row
};

/// Rows by camera for one sequence, with each row's frame period.
std::map<std::string, Group> byCamera(const SequenceResult& seq) {
  std::map<std::string, Group> groups;
  for (const FrameRow& r : seq.rows) groups[r.camera].rows.push_back(&r);
  for (auto& [name, g] : groups) {
    std::vector<double> dt;
    for (std::size_t i = 1; i < g.rows.size(); ++i)
      dt.push_back(1e-9 *
                   static_cast<double>(g.rows[i]->timestamp_ns - g.rows[i - 1]->timestamp_ns));
    const double period = dt.empty() ? 0.0 : statsOf(dt).median;
    g.frame_period_s.assign(g.rows.size(), period);
  }
  return groups;
}

Json groupJson(const Group& g) {
  std::vector<double> box_err, box_deg, box_meas, hole_err, hole_meas, score, best, gain,
      better_gain;
  int tags = 0, box_measured = 0, hole_found = 0, any_occluded = 0, hole_occluded = 0;
  long in_frame = 0, occluded = 0;
  double time_hole_s = 0.0, time_any_s = 0.0;
  int fov_frames = 0, better = 0;
  std::map<std::string, int> occluders;
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    const FrameRow& r = *g.rows[i];
    tags += r.n_tags > 0;
    box_measured += r.box_measured;
    hole_found += r.hole_measured;
    box_err.push_back(r.box_error_m);
    box_deg.push_back(r.box_error_deg);
    box_meas.push_back(r.box_measured_error_m);
    hole_err.push_back(r.hole_error_m);
    hole_meas.push_back(r.hole_measured_error_m);
    in_frame += r.features_in_frame;
    occluded += r.features_occluded;
    if (r.features_occluded > 0) {
      ++any_occluded;
      time_any_s += g.frame_period_s[i];
    }
    if (r.hole_occluded) {
      ++hole_occluded;
      time_hole_s += g.frame_period_s[i];
    }
    for (const std::string& o : r.occluders) ++occluders[o];
    if (std::isfinite(r.fov_score)) {
      ++fov_frames;
      score.push_back(r.fov_score);
      best.push_back(r.fov_best_score);
      gain.push_back(r.fov_best_score - r.fov_score);
      if (r.better_yaw) {
        ++better;
        better_gain.push_back(r.fov_best_score - r.fov_score);
      }
    }
  }
  const int n = static_cast<int>(g.rows.size());
  Json j;
  j["frames"] = n;
  j["detection_rate"] = num(fraction(tags, n));
  j["box_measured_rate"] = num(fraction(box_measured, n));
  j["hole_found_rate"] = num(fraction(hole_found, n));
  j["box_error_m"] = toJson(statsOf(box_err));
  j["box_error_deg"] = toJson(statsOf(box_deg));
  j["box_measured_error_m"] = toJson(statsOf(box_meas));
  j["hole_error_m"] = toJson(statsOf(hole_err));
  j["hole_measured_error_m"] = toJson(statsOf(hole_meas));
  j["frames_with_a_hidden_feature"] = any_occluded;
  j["time_a_feature_hidden_s"] = time_any_s;
  j["frames_hole_hidden"] = hole_occluded;
  j["time_hole_hidden_s"] = time_hole_s;
  j["feature_hidden_rate"] = num(in_frame > 0 ? static_cast<double>(occluded) / in_frame : kNaN);
  j["occluders"] = Json::object();
  for (const auto& [name, count] : occluders) j["occluders"][name] = count;
  j["fov"] = {{"frames", fov_frames},
              {"score", toJson(statsOf(score))},
              {"best_score", toJson(statsOf(best))},
              {"gain", toJson(statsOf(gain))},
              {"better_yaw_fraction", num(fraction(better, fov_frames))},
              {"gain_when_better", toJson(statsOf(better_gain))}};
  return j;
}

std::string mm(const Json& v) {
  if (v.is_null()) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", 1e3 * v.get<double>());
  return b;
}
std::string fixed(const Json& v, const char* format) {
  if (v.is_null()) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), format, v.get<double>());
  return b;
}

std::string tableHeader() {
  return "| sequence | camera | frames | tags seen | box err median / p95 / max [mm] | hole err "
         "median / p95 / max [mm] | hole found | hole hidden [s] | FoV score median | better yaw "
         "| gain median |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string tableRow(const std::string& sequence, const std::string& camera, const Json& g) {
  const auto triple = [](const Json& s) {
    return mm(s["median"]) + " / " + mm(s["p95"]) + " / " + mm(s["max"]);
  };
  const Json& fov = g["fov"];
  return "| " + sequence + " | " + camera + " | " + std::to_string(g["frames"].get<int>()) + " | " +
         fixed(g["detection_rate"], "%.2f") + " | " + triple(g["box_error_m"]) + " | " +
         triple(g["hole_error_m"]) + " | " + fixed(g["hole_found_rate"], "%.2f") + " | " +
         fixed(g["time_hole_hidden_s"], "%.2f") + " | " + fixed(fov["score"]["median"], "%.2f") +
         " | " + fixed(fov["better_yaw_fraction"], "%.2f") + " | " +
         fixed(fov["gain"]["median"], "%.2f") + " |\n";
}

}  // namespace

Stats statsOf(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  Stats s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(values.size() - 1, lo + 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = values.back();
  return s;
}

void writeCampaign(const std::string& out_dir, std::vector<SequenceResult> sequences,
                   const std::vector<std::string>& plots) {
  std::sort(sequences.begin(), sequences.end(),
            [](const SequenceResult& a, const SequenceResult& b) { return a.name < b.name; });
  Json summary;
  summary["sequences"] = Json::array();
  std::map<std::string, Group> pooled;
  int total = 0, evaluated = 0, skipped_frames = 0;
  std::map<std::string, int> by_reason;
  Json skipped = Json::array();
  std::vector<double> wall, stage[7];
  for (const SequenceResult& seq : sequences) {
    Json s;
    s["name"] = seq.name;
    s["dataset"] = seq.dir;
    s["frames_total"] = seq.frames_total;
    s["frames_evaluated"] = seq.rows.size();
    s["frames_skipped"] = seq.frames_skipped;
    s["has_groundtruth"] = seq.has_groundtruth;
    s["cameras"] = Json::object();
    for (const auto& [camera, g] : byCamera(seq)) {
      s["cameras"][camera] = groupJson(g);
      Group& p = pooled[camera];
      p.rows.insert(p.rows.end(), g.rows.begin(), g.rows.end());
      p.frame_period_s.insert(p.frame_period_s.end(), g.frame_period_s.begin(),
                              g.frame_period_s.end());
    }
    summary["sequences"].push_back(s);
    total += seq.frames_total;
    evaluated += static_cast<int>(seq.rows.size());
    skipped_frames += seq.frames_skipped;
    for (const Skipped& k : seq.skipped) {
      ++by_reason[k.reason];
      skipped.push_back({{"sequence", seq.name},
                         {"file", k.file},
                         {"line", k.line},
                         {"reason", k.reason},
                         {"detail", k.detail},
                         {"frame", k.frame}});
    }
    wall.push_back(seq.wall_s);
    for (const FrameRow& r : seq.rows) {
      const double ms[7] = {r.ms.decode, r.ms.detect,    r.ms.box, r.ms.hole,
                            r.ms.track,  r.ms.occlusion, r.ms.fov};
      for (int i = 0; i < 7; ++i) stage[i].push_back(ms[i]);
    }
  }
  Json campaign;
  campaign["sequences"] = sequences.size();
  campaign["frames_total"] = total;
  campaign["frames_evaluated"] = evaluated;
  campaign["frames_skipped"] = skipped_frames;
  campaign["cameras"] = Json::object();
  for (const auto& [camera, g] : pooled) campaign["cameras"][camera] = groupJson(g);
  summary["campaign"] = campaign;
  summary["skipped_by_reason"] = Json::object();
  for (const auto& [reason, count] : by_reason) summary["skipped_by_reason"][reason] = count;
  summary["skipped"] = skipped;
  static const char* kStages[7] = {"decode", "detect", "box", "hole", "track", "occlusion", "fov"};
  Json timing;
  double wall_sum = 0.0;
  for (double w : wall) wall_sum += w;
  timing["sequence_wall_s_sum"] = wall_sum;
  timing["frames_per_second_per_sequence"] = num(wall_sum > 0 ? evaluated / wall_sum : kNaN);
  for (int i = 0; i < 7; ++i) timing["stage_ms"][kStages[i]] = toJson(statsOf(stage[i]));
  summary["timing"] = timing;

  const std::string summary_path = out_dir + "/summary.json";
  std::ofstream js(summary_path);
  if (!js) throw Error(summary_path, "cannot write");
  js << summary.dump(2) << "\n";
  if (!js) throw Error(summary_path, "write failed");

  // The report: campaign, sequences, plots, skipped items; the timings last.
  std::string md = "# samfov eval report\n\n";
  md += std::to_string(sequences.size()) + " sequences, " + std::to_string(evaluated) +
        " camera frames evaluated, " + std::to_string(skipped_frames) + " skipped (of " +
        std::to_string(total) + ").\n\n";
  md +=
      "Errors are the tracker's estimate after each frame against the ground truth (box: its "
      "frame O; hole: the mouth centre), in W. \"hole hidden\": the hole centre is in the "
      "image but a shape hides it (the FoV module's ray tests at the recorded joint state). "
      "FoV scores are cam0's at the recorded yaw; \"better yaw\": the fraction of frames "
      "where the optimizer's yaw beats it by its hysteresis margin; gain: its score minus the "
      "recorded one.\n\n";
  md += "## Campaign\n\n" + tableHeader();
  for (const auto& [camera, g] : campaign["cameras"].items()) md += tableRow("all", camera, g);
  md += "\n## Sequences\n\n" + tableHeader();
  for (const Json& s : summary["sequences"])
    for (const auto& [camera, g] : s["cameras"].items())
      md += tableRow(s["name"].get<std::string>(), camera, g);
  if (!plots.empty()) {
    md += "\n## Plots\n\n";
    for (const std::string& p : plots) md += "![" + p + "](" + p + ")\n\n";
  }
  md += "\n## Skipped\n\n";
  if (by_reason.empty()) md += "Nothing was skipped.\n";
  for (const auto& [reason, count] : by_reason)
    md += "- " + reason + ": " + std::to_string(count) + "\n";
  const std::size_t listed = std::min<std::size_t>(skipped.size(), 100);
  if (listed > 0) md += "\n| sequence | file | line | reason | detail |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < listed; ++i) {
    const Json& k = skipped[i];
    md += "| " + k["sequence"].get<std::string>() + " | " + k["file"].get<std::string>() + " | " +
          std::to_string(k["line"].get<int>()) + " | " + k["reason"].get<std::string>() + " | " +
          k["detail"].get<std::string>() + " |\n";
  }
  if (skipped.size() > listed)
    md += "\n(" + std::to_string(skipped.size() - listed) + " more in summary.json)\n";
  md += "\n## Timing\n\nStage medians per frame [ms]:";
  for (int i = 0; i < 7; ++i)
    md += std::string(" ") + kStages[i] + " " +
          fixed(timing["stage_ms"][kStages[i]]["median"], "%.2f") + (i < 6 ? "," : ".\n");
  const std::string report_path = out_dir + "/report.md";
  std::ofstream rep(report_path);
  if (!rep) throw Error(report_path, "cannot write");
  rep << md;
  if (!rep) throw Error(report_path, "write failed");
}

}  // namespace samfov::eval
