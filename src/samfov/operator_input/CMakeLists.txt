# operator_input: the operator's input devices behind one interface (operator_input.hpp): a
# scripted CSV and SDL2 game controllers. SDL2 stays private: only sdl_input.cpp includes it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SAMFOV_SDL2 REQUIRED IMPORTED_TARGET sdl2)
samfov_add_module(operator_input
  SOURCES script_input.cpp sdl_input.cpp
  DEPS samfov::core
  PRIVATE_DEPS PkgConfig::SAMFOV_SDL2)
