find_package(nlohmann_json REQUIRED)
samfov_add_module(mission
  SOURCES scenario.cpp ee_trajectory.cpp run_log.cpp run_metrics.cpp closed_loop_runner.cpp
  DEPS samfov::core samfov::model samfov::control samfov::sim
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# tools/plot_sim.py of the source tree (runPlotScript).
target_compile_definitions(samfov_mission PRIVATE SAMFOV_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
