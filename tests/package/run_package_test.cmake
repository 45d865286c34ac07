# cmake -P script of the package_find_package test (see CMakeLists.txt).
foreach(var SAMFOV_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_package_test.cmake: ${var} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
run_step("cmake --install" ${CMAKE_COMMAND} --install ${SAMFOV_BUILD_DIR} --prefix ${prefix})
# No build type: the consumer compiles fastest without optimisation.
run_step("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build
  -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINK_FLAGS}")
run_step("build consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)

# The consumer loads the installed URDF; the model's total mass is the sum of the URDF's moving
# links (platform, cam0, arm base, links 1-7, peg, cam1).
file(GLOB_RECURSE urdf ${prefix}/*/samfov/models/sam.urdf)
if(NOT urdf)
  message(FATAL_ERROR "sam.urdf was not installed under ${prefix}")
endif()
run_step("run consumer" ${WORK_DIR}/build/samfov_consumer ${urdf})
message(STATUS "consumer printed: ${step_output}")
if(NOT step_output MATCHES "total_mass 40\\.639")
  message(FATAL_ERROR "unexpected consumer output: ${step_output}")
endif()
