samfov_add_test(core_rotation_spatial_test SOURCES rotation_spatial_test.cpp DEPS samfov::core)
samfov_add_test(core_io_test SOURCES io_test.cpp DEPS samfov::core)
samfov_add_test(core_input_test SOURCES input_test.cpp DEPS samfov::core)
