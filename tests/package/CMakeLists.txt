# find_package(samfov) works after `cmake --install`: install this build tree into a temporary
# prefix, then configure, build and run the consumer project in consumer/ against that prefix.
# A sanitizer build's static libraries need the sanitizer runtimes at the consumer's link too.
set(consumer_link_flags "")
if(SAMFOV_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSAMFOV_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCONSUMER_LINK_FLAGS=${consumer_link_flags}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_package_test.cmake)
set_tests_properties(package_find_package PROPERTIES LABELS package TIMEOUT 300)
