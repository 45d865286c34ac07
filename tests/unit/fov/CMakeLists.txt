find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET_F64 REQUIRED IMPORTED_TARGET bullet-float64)
samfov_add_test(test_fov_geometry SOURCES test_geometry.cpp
  DEPS samfov::fov PkgConfig::BULLET_F64)
target_compile_definitions(test_fov_geometry PRIVATE BT_USE_DOUBLE_PRECISION)
samfov_add_test(test_fov_predictor SOURCES test_arm_predictor.cpp DEPS samfov::fov)
samfov_add_test(test_fov_optimizer SOURCES test_optimizer.cpp DEPS samfov::fov TIMEOUT 300)
