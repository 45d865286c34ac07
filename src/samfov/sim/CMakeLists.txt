# Bullet in double precision: Debian's float64 build, whose pkg-config file carries
# -DBT_USE_DOUBLE_PRECISION. Only this module's sources include Bullet headers (pimpl).
# From control, sim uses only the header-only robot_interface.hpp; it still declares the
# dependency, so the layering is explicit and holds for installed headers too.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET_F64 REQUIRED IMPORTED_TARGET bullet-float64)
samfov_add_module(sim
  SOURCES bullet_simulator.cpp fault_injector.cpp
  DEPS samfov::model samfov::control
  PRIVATE_DEPS PkgConfig::BULLET_F64)
# Belt and braces: every TU of this target that includes Bullet must see the same precision.
target_compile_definitions(samfov_sim PRIVATE BT_USE_DOUBLE_PRECISION)
