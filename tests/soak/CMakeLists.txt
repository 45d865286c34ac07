# The soak program (tools/soak.sh): not a ctest, it runs for hours.
add_executable(samfov_soak soak_main.cpp)
target_link_libraries(samfov_soak PRIVATE samfov::mission)
set_target_properties(samfov_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
samfov_warnings(samfov_soak)
