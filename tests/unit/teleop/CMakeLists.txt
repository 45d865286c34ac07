samfov_add_test(test_teleop_unit
  SOURCES test_tool_reference.cpp test_shared_control.cpp test_virtual_fixture.cpp
          test_teleop_config.cpp
  DEPS samfov::teleop)
samfov_add_test(test_teleop_stick_directions SOURCES test_stick_directions.cpp
  DEPS samfov::teleop samfov::fov)
