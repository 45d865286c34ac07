# The examples (examples/README.md). Only samfov::<module> targets are named here, so the same file
# builds them in samfov's own tree (the aliases) and against an install (the imported targets of
# find_package(samfov)): tests/install/consumer adds this folder that way.
add_executable(example_load_model load_model.cpp)
target_link_libraries(example_load_model PRIVATE samfov::model)
add_executable(example_controller_vs_sim controller_vs_sim.cpp)
target_link_libraries(example_controller_vs_sim PRIVATE samfov::control samfov::sim)
add_executable(example_detect_box detect_box.cpp)
target_link_libraries(example_detect_box PRIVATE samfov::perception)

set(SAMFOV_EXAMPLES load_model controller_vs_sim detect_box)
foreach(example ${SAMFOV_EXAMPLES})
  set_target_properties(example_${example} PROPERTIES OUTPUT_NAME ${example}
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(COMMAND samfov_warnings)
    samfov_warnings(example_${example})
  endif()
endforeach()

# In samfov's tree: each example is a ctest that checks its output (check_example.cmake, which
# the install test runs on the installed build of the examples too). detect_box's image is
# rendered by the samfov CLI first.
if(SAMFOV_BUILD_TESTS AND TARGET samfov)
  foreach(example ${SAMFOV_EXAMPLES})
    add_test(NAME example_${example}
      COMMAND ${CMAKE_COMMAND} -DEXAMPLE=${example} -DEXE=$<TARGET_FILE:example_${example}>
        -DSAMFOV_CLI=$<TARGET_FILE:samfov> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/run_${example}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/check_example.cmake)
    set_tests_properties(example_${example} PROPERTIES LABELS "integration;example" TIMEOUT 120)
  endforeach()
endif()
