find_package(nlohmann_json REQUIRED)
set(SAMFOV_MISSION_SOURCES scenario.cpp ee_trajectory.cpp run_log.cpp run_metrics.cpp)
set(SAMFOV_MISSION_DEPS samfov::core samfov::model)
if(TARGET samfov_control AND TARGET samfov_sim)
  list(APPEND SAMFOV_MISSION_SOURCES closed_loop_runner.cpp)
  list(APPEND SAMFOV_MISSION_DEPS samfov::control samfov::sim)
endif()
samfov_add_module(mission
  SOURCES ${SAMFOV_MISSION_SOURCES}
  DEPS ${SAMFOV_MISSION_DEPS}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# tools/plot_sim.py of the source tree (runPlotScript).
target_compile_definitions(samfov_mission PRIVATE SAMFOV_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
