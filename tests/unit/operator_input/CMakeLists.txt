samfov_add_test(test_operator_input_script SOURCES test_script_input.cpp
  DEPS samfov::operator_input)
# The SDL test drives SDL's virtual game controller itself, so it includes SDL too.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SAMFOV_SDL2 REQUIRED IMPORTED_TARGET sdl2)
samfov_add_test(test_operator_input_sdl SOURCES test_sdl_input.cpp
  DEPS samfov::operator_input PkgConfig::SAMFOV_SDL2)
