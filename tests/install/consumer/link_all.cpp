// Uses one function of every installed samfov module, so each library and its dependencies must
// link from the install, and checks that the installed data folder is complete and self-contained:
//   link_all DATA_DIR
// loads the default model, gains, cameras, FoV and teleop configs and calibration targets through
// the lookup (samfov::dataDir()), and every scenario and mission under DATA_DIR/datasets, whose
// relative paths (scene:, urdf:) must resolve inside DATA_DIR. Prints "link_all: ok" at the end.
#include <filesystem>
#include <iostream>
#include <string>

#include "samfov/calibration/calibration_target.hpp"
#include "samfov/control/controller_gains_io.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/resources.hpp"
#include "samfov/dataset/sensor_yaml.hpp"
#include "samfov/eval/shard.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/mission/mission_spec.hpp"
#include "samfov/mission/scenario.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/operator_input/script_input.hpp"
#include "samfov/operator_web/input_json.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/default_camera_path.hpp"
#include "samfov/render/scene_renderer.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace fs = std::filesystem;

namespace {

// `path` (resolved) lies inside `dir`.
bool isInside(const std::string& path, const fs::path& dir) {
  const std::string p = fs::weakly_canonical(path).string();
  const std::string d = fs::weakly_canonical(dir).string() + "/";
  return p.compare(0, d.size(), d) == 0;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw samfov::Error("link_all", what);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: link_all DATA_DIR\n";
    return 2;
  }
  const fs::path data_dir = argv[1];
  try {
    std::cout << "dataDir() = " << samfov::dataDir() << "\n";
    // model, control, perception, calibration, fov through the default paths.
    const samfov::RobotModel model = samfov::loadUrdf(samfov::defaultUrdfPath());
    const samfov::Scene scene = samfov::loadScene(samfov::defaultScenePath());
    samfov::loadControllerGains(samfov::defaultControllerGainsPath());
    const samfov::CameraModel cam0 =
        samfov::loadCameraCalibration(samfov::defaultCameraPath("cam0"));
    samfov::loadCameraCalibration(samfov::defaultCameraPath("cam1"));
    samfov::fov::loadFovConfig(samfov::fov::defaultFovConfigPath());
    int targets = 0;
    for (const auto& entry : fs::directory_iterator(samfov::dataPath("calib/targets"))) {
      if (entry.path().extension() != ".yaml") continue;
      samfov::loadCalibrationTarget(entry.path().string());
      ++targets;
    }
    // dataset, render, eval, sim: one call each (no file needed).
    samfov::dataset::CameraSensor sensor;
    sensor.camera = cam0;
    require(!samfov::dataset::sensorYamlText(sensor).empty(), "empty sensor.yaml text");
    require(samfov::loopRenderOptions().supersample >= 1, "loop render options");
    require(samfov::eval::parseShard("2/3").index == 2, "parseShard");
    // operator_input, operator_web, teleop: the teleop file and the shipped script, one parse.
    samfov::teleop::loadTeleopConfig(samfov::teleop::defaultTeleopConfigPath());
    samfov::teleop::loadInputScript(
        (data_dir / "datasets" / "teleop" / "shared_insertion.csv").string());
    samfov::teleop::OperatorInput input;
    std::string error;
    require(samfov::teleop::parseInputJson(R"({"buttons": {"deadman": true}})", &input, &error),
            "parseInputJson: " + error);
    samfov::BulletSimulator sim(model, samfov::SimParams{});
    sim.advance();
    std::cout << "model '" << model.name << "', scene with " << scene.tags.size() << " tags, cam0 "
              << cam0.width << "x" << cam0.height << ", " << targets
              << " calibration targets, sim t = " << sim.time() << " s\n";

    // mission: every installed scenario and mission, their relative paths inside DATA_DIR.
    int scenarios = 0, missions = 0;
    for (const auto& entry : fs::directory_iterator(data_dir / "datasets" / "scenarios")) {
      if (entry.path().extension() != ".yaml") continue;
      const samfov::mission::Scenario s = samfov::mission::loadScenario(entry.path().string());
      require(s.urdf_path.empty() || isInside(s.urdf_path, data_dir),
              entry.path().string() + ": urdf " + s.urdf_path + " is outside " + data_dir.string());
      ++scenarios;
    }
    for (const auto& entry : fs::directory_iterator(data_dir / "datasets" / "missions")) {
      if (entry.path().extension() != ".yaml") continue;
      const samfov::mission::MissionSpec m = samfov::mission::loadMission(entry.path().string());
      require(isInside(m.scene_path, data_dir), entry.path().string() + ": scene " + m.scene_path +
                                                    " is outside " + data_dir.string());
      ++missions;
    }
    require(scenarios > 0 && missions > 0, "no scenario or mission installed");
    std::cout << scenarios << " scenarios and " << missions << " missions load from "
              << data_dir.string() << "\nlink_all: ok\n";
  } catch (const samfov::Error& e) {
    std::cerr << "link_all: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
