# The operator page's server over real sockets (port 0), and its input parser.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SAMFOV_HTTPLIB REQUIRED cpp-httplib>=0.11)
samfov_add_test(test_operator_input_json SOURCES test_input_json.cpp DEPS samfov::operator_web)
samfov_add_test(test_operator_server SOURCES test_operator_server.cpp
  DEPS samfov::operator_web ${SAMFOV_HTTPLIB_LINK_LIBRARIES})
target_compile_options(test_operator_server PRIVATE ${SAMFOV_HTTPLIB_CFLAGS})
