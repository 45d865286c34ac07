# samfov as an installed package (issue 15): `cmake --install` this build into a temporary prefix,
# build consumer/ (every module target, and examples/) against it with find_package(samfov), run
# them outside the source tree, and check that the installed CLI uses <prefix>/share/samfov.
# run_install_test.cmake lists every step. A sanitizer build's static libraries need the
# sanitizer runtimes at the consumer's link too.
set(consumer_link_flags "")
if(SAMFOV_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSAMFOV_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DSAMFOV_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCONSUMER_LINK_FLAGS=${consumer_link_flags}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "integration;package" TIMEOUT 400)
