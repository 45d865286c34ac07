find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
samfov_add_module(mission
  SOURCES scenario.cpp loop_setup.cpp ee_trajectory.cpp run_log.cpp run_metrics.cpp
          closed_loop_runner.cpp mission_spec.cpp yaml_file_path.cpp peg_in_hole.cpp mission_video.cpp
          mission_runner.cpp loop_recorder.cpp sim_camera_recorder.cpp camera_faults.cpp
          camera_rig.cpp
  DEPS samfov::core samfov::model samfov::control samfov::sim samfov::perception samfov::render
       samfov::fov
  PRIVATE_DEPS samfov::dataset nlohmann_json::nlohmann_json ${OpenCV_LIBS})
