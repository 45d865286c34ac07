#pragma once
// Scripted operators and log reading for the teleop integration tests.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "samfov/mission/mission_spec.hpp"
#include "samfov/operator_input/script_input.hpp"
#include "samfov/teleop/teleop_runner.hpp"

namespace samfov::teleop::test {

/// A script as segments: from t_s on, these axes and buttons (others 0), one row per 50 ms
/// until the next segment (so the input stays live), the last segment's row once.
struct Segment {
  double t_s;
  std::map<int, double> axes;
  std::vector<int> buttons;
};

inline std::vector<ScriptRow> rows(const std::vector<Segment>& segments, double step = 0.05) {
  std::vector<ScriptRow> out;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const double end = i + 1 < segments.size() ? segments[i + 1].t_s : s.t_s + step / 2;
    for (double t = s.t_s; t < end - 1e-9; t += step) {
      ScriptRow r;
      r.t_s = t;
      for (const auto& [a, v] : s.axes) r.input.axes[static_cast<std::size_t>(a)] = v;
      for (int b : s.buttons) r.input.buttons[static_cast<std::size_t>(b)] = true;
      out.push_back(r);
    }
  }
  return out;
}

/// log.csv as columns by name.
inline std::map<std::string, std::vector<double>> readLog(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::size_t i = 0;
    for (std::string c; std::getline(row, c, ',') && i < names.size(); ++i) {
      if (names[i] == "state") continue;
      cols[names[i]].push_back(std::strtod(c.c_str(), nullptr));
    }
  }
  return cols;
}

inline mission::MissionSpec defaultMission() {
  return mission::loadMission(SAMFOV_SOURCE_DIR "/datasets/missions/peg_in_hole.yaml");
}

}  // namespace samfov::teleop::test
