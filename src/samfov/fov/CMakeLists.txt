# fov: where to turn the base so that cam0 sees the targets. Bullet (collision only, double
# precision as in sim) and Ceres stay private: no header of this module includes them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET_F64 REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Ceres REQUIRED)
samfov_add_module(fov
  SOURCES segment_distance.cpp view_targets.cpp fov_config_io.cpp arm_predictor.cpp
          occlusion_oracle.cpp view_objective.cpp fov_optimizer.cpp yaw_planner.cpp
  DEPS samfov::model samfov::control samfov::perception samfov::core
  PRIVATE_DEPS PkgConfig::BULLET_F64 Ceres::ceres)
target_compile_definitions(samfov_fov PRIVATE BT_USE_DOUBLE_PRECISION)
