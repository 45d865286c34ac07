# Runs one example and checks what it printed (ctest example_<name>, and tests/install on the
# examples built against an install):
#   cmake -DEXAMPLE=<name> -DEXE=<program> -DSAMFOV_CLI=<samfov> -DWORK_DIR=<dir>
#         -P check_example.cmake
# The program runs in WORK_DIR with the caller's environment (SAMFOV_DATA_DIR included).
foreach(var EXAMPLE EXE SAMFOV_CLI WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_example.cmake: ${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# run(<command...>): fails unless it exits 0; leaves its stdout in `out`.
function(run)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR}
    RESULT_VARIABLE result OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "'${ARGN}' failed (${result}):\n${stdout}\n${stderr}")
  endif()
  set(out "${stdout}" PARENT_SCOPE)
endfunction()

# expect(<regex>): `out` must match.
function(expect regex)
  if(NOT out MATCHES "${regex}")
    message(FATAL_ERROR "${EXAMPLE}: expected output matching '${regex}', got:\n${out}")
  endif()
endfunction()

# expect_within(<regex with one number group> <min> <max>): the number printed is in [min, max].
function(expect_within regex min max)
  expect("${regex}")
  string(REGEX MATCH "${regex}" match "${out}")
  set(value ${CMAKE_MATCH_1})
  if(value LESS ${min} OR value GREATER ${max})
    message(FATAL_ERROR "${EXAMPLE}: '${match}': ${value} is outside [${min}, ${max}]")
  endif()
  message(STATUS "${EXAMPLE}: ${match} (within [${min}, ${max}])")
endfunction()

set(number "(-?[0-9]+(\\.[0-9]+)?(e[-+]?[0-9]+)?)")
if(EXAMPLE STREQUAL "load_model")
  run(${EXE})
  expect("total mass 40\\.639 kg")
  expect("M symmetric positive definite: yes")
  expect_within("\\|g\\(q\\) - rnea\\(q, 0, 0\\)\\| = ${number} Nm" 0 1e-9)
  expect("tool_tip in W: position")
elseif(EXAMPLE STREQUAL "controller_vs_sim")
  run(${EXE} 30)
  expect_within("base yaw: target ${number} deg" 29.999 30.001)
  expect_within("final ${number} deg" 29.5 30.5)
  expect_within("A1 turned by ${number} deg" 10 40)
  expect_within("tool-tip deviation: max ${number} mm" 0 2)
  expect("controller steps not ok: 0 of 4000")
elseif(EXAMPLE STREQUAL "detect_box")
  # The mission's start: cam0 sees the box's tags (the arm hides the hole, not the tags). The
  # renderer reports the true T_C_O, which the detected pose must match.
  run(${SAMFOV_CLI} render --camera cam0 --q 0,0,-16.2,0,68.3,0,84.5,0 --deg --gray
    --out ${WORK_DIR}/cam0.png)
  set(truth "${out}")
  run(${EXE} ${WORK_DIR}/cam0.png)
  expect("box pose: ok")
  string(REGEX MATCH "T_C_O translation \\[m\\]: ${number} ${number} ${number}" match "${out}")
  if(NOT match)
    message(FATAL_ERROR "detect_box: no T_C_O translation in:\n${out}")
  endif()
  set(detected ${CMAKE_MATCH_1} ${CMAKE_MATCH_4} ${CMAKE_MATCH_7})
  # |detected - true| <= 10 mm per axis (CMake has no float arithmetic; the plots need python3).
  foreach(axis 0 1 2)
    string(JSON true_value GET "${truth}" T_C_O ${axis} 3)
    list(GET detected ${axis} value)
    execute_process(COMMAND /usr/bin/python3 -c "print(abs(${value} - (${true_value})) * 1e3)"
      OUTPUT_VARIABLE error_mm OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT error_mm MATCHES "^[0-9.e+-]+$" OR error_mm GREATER 10)
      message(FATAL_ERROR "detect_box: T_C_O axis ${axis}: detected ${value}, true ${true_value} m")
    endif()
    message(STATUS "detect_box: T_C_O axis ${axis}: detected ${value} m, true ${true_value} m, "
      "error ${error_mm} mm")
  endforeach()
else()
  message(FATAL_ERROR "check_example.cmake: unknown example '${EXAMPLE}'")
endif()
message(STATUS "${EXAMPLE} printed:\n${out}")
