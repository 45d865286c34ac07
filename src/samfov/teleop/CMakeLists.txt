# teleop: shared-control teleoperation on the simulator (operator twist, FoV-driven yaw,
# autonomy hand-over) in real time or fast. OpenCV draws the operator's view; it stays private.
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)
samfov_add_module(teleop
  SOURCES teleop_config.cpp operator_frame.cpp tool_reference.cpp virtual_fixture.cpp
          shared_control.cpp camera_worker.cpp teleop_runner.cpp
  DEPS samfov::core samfov::model samfov::control samfov::perception samfov::fov
       samfov::mission samfov::operator_input
  PRIVATE_DEPS samfov::render samfov::sim nlohmann_json::nlohmann_json ${OpenCV_LIBS}
               Threads::Threads)
