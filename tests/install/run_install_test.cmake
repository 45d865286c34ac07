# cmake -P script of the install_consumer test (see CMakeLists.txt). Steps:
#  1. cmake --install the build into WORK_DIR/prefix; check the layout (headers of every module,
#     libraries, CLI, data) and that recordings and third-party data are not installed;
#  2. configure and build consumer/ (find_package(samfov) with every module, examples/);
#  3. from a folder outside the source tree, run link_all and the examples (check_example.cmake)
#     with SAMFOV_DATA_DIR = <prefix>/share/samfov (the source tree out of the lookup) and unset;
#  4. the installed CLI without SAMFOV_DATA_DIR: `samfov model` reads <prefix>/share/samfov and
#     `samfov sim` runs the installed plot script; a bogus SAMFOV_DATA_DIR fails with one line;
#  5. the prefix moved elsewhere: the CLI follows it.
foreach(var SAMFOV_BUILD_DIR SAMFOV_SOURCE_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_install_test.cmake: ${var} is not set")
  endif()
endforeach()

# run(<what> <command...>) in `cwd`: fails unless it exits 0; its stdout in `out`.
function(run what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${cwd}
    RESULT_VARIABLE result OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${stdout}\n${stderr}")
  endif()
  set(out "${stdout}" PARENT_SCOPE)
endfunction()

# require_text(<text> <literal> <message>): fails with the message and the text unless it contains it.
function(require_text text literal what)
  string(FIND "${text}" "${literal}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what} (no '${literal}' in):\n${text}")
  endif()
endfunction()

function(step what)
  string(TIMESTAMP now "%s")
  math(EXPR elapsed "${now} - ${start_s}")
  message(STATUS "[${elapsed} s] ${what}")
endfunction()

string(TIMESTAMP start_s "%s")
set(prefix ${WORK_DIR}/prefix)
set(data ${prefix}/share/samfov)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(cwd ${WORK_DIR})
unset(ENV{SAMFOV_DATA_DIR})

# 1. install and layout
run("cmake --install" ${CMAKE_COMMAND} --install ${SAMFOV_BUILD_DIR} --prefix ${prefix})
step("installed into ${prefix}")
set(modules core model control perception dataset render calibration fov eval sim mission)
foreach(module ${modules})
  file(GLOB headers ${prefix}/include/samfov/${module}/*.hpp)
  file(GLOB sources ${SAMFOV_SOURCE_DIR}/src/samfov/${module}/*.hpp)
  list(LENGTH headers n_installed)
  list(LENGTH sources n_source)
  if(NOT n_installed EQUAL n_source OR n_source EQUAL 0)
    message(FATAL_ERROR "include/samfov/${module}: ${n_installed} headers, the source has ${n_source}")
  endif()
  file(GLOB_RECURSE lib ${prefix}/lib*/libsamfov_${module}.a)
  if(NOT lib)
    message(FATAL_ERROR "libsamfov_${module}.a was not installed")
  endif()
endforeach()
foreach(file bin/samfov share/samfov/models/sam.urdf share/samfov/models/scene.yaml
    share/samfov/models/controller/default_gains.yaml share/samfov/models/fov/default.yaml
    share/samfov/calib/cam0.yaml share/samfov/calib/cam1.yaml share/samfov/calib/targets
    share/samfov/datasets/scenarios/fig3_torque.yaml share/samfov/datasets/missions/peg_in_hole.yaml
    share/samfov/models/teleop/default.yaml share/samfov/datasets/teleop/shared_insertion.csv
    share/samfov/tools/plot_sim.py share/samfov/tools/plot_run.py share/samfov/tools/plot_teleop.py)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "${file} was not installed")
  endif()
endforeach()
# models/ and calib/ are installed whole: every file of the source folders.
foreach(folder models calib)
  file(GLOB_RECURSE files RELATIVE ${SAMFOV_SOURCE_DIR}/${folder} ${SAMFOV_SOURCE_DIR}/${folder}/*)
  foreach(file ${files})
    if(NOT file MATCHES "~$" AND NOT EXISTS ${data}/${folder}/${file})
      message(FATAL_ERROR "${folder}/${file} was not installed")
    endif()
  endforeach()
endforeach()
foreach(folder datasets/recordings datasets/third_party)
  if(EXISTS ${data}/${folder})
    message(FATAL_ERROR "${folder} must not be installed")
  endif()
endforeach()

# 2. the consumer. No build type: it compiles fastest without optimisation.
run("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/consumer
  -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DSAMFOV_EXAMPLES_DIR=${SAMFOV_SOURCE_DIR}/examples
  "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINK_FLAGS}")
require_text("${out}" "data in ${data}" "samfov_DATA_DIR is not ${data}")
step("consumer configured")
run("build consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
step("consumer built")

# 3. link_all and the examples, from a folder outside the source tree.
string(RANDOM LENGTH 8 tag)
set(cwd /tmp/samfov-install-test-${tag})
if(DEFINED ENV{TMPDIR})
  set(cwd $ENV{TMPDIR}/samfov-install-test-${tag})
endif()
file(MAKE_DIRECTORY ${cwd})
foreach(data_env "${data}" "")
  if(data_env)
    set(ENV{SAMFOV_DATA_DIR} ${data_env})
    set(how "SAMFOV_DATA_DIR=${data_env}")
  else()
    unset(ENV{SAMFOV_DATA_DIR})
    set(how "SAMFOV_DATA_DIR unset")
  endif()
  run("link_all (${how})" ${WORK_DIR}/consumer/link_all ${data})
  require_text("${out}" "link_all: ok" "link_all (${how})")
  message(STATUS "link_all (${how}):\n${out}")
  if(data_env)
    require_text("${out}" "dataDir() = ${data}\n" "link_all did not use SAMFOV_DATA_DIR")
  endif()
  foreach(example load_model controller_vs_sim detect_box)
    run("example ${example} (${how})" ${CMAKE_COMMAND} -DEXAMPLE=${example}
      -DEXE=${WORK_DIR}/consumer/examples/${example} -DSAMFOV_CLI=${prefix}/bin/samfov
      -DWORK_DIR=${cwd}/${example} -P ${SAMFOV_SOURCE_DIR}/examples/check_example.cmake)
    message(STATUS "${example} (${how}):\n${out}")
    if(data_env AND example STREQUAL "load_model")
      require_text("${out}" "from ${data}/models/sam.urdf" "load_model did not use SAMFOV_DATA_DIR")
    endif()
  endforeach()
  step("link_all and the examples passed (${how})")
endforeach()

# 4. the installed CLI finds its own data folder (no SAMFOV_DATA_DIR), runs the installed plot
#    script, and refuses a bogus SAMFOV_DATA_DIR.
unset(ENV{SAMFOV_DATA_DIR})
run("samfov model" ${prefix}/bin/samfov model)
require_text("${out}" "from ${data}/models/sam.urdf" "the installed samfov model")
file(WRITE ${cwd}/short.yaml "description: install test\nmode: torque\nduration_s: 0.2\n"
  "base_yaw_target_deg: 5\nyaw_step_at_s: 0.05\n")
run("samfov sim" ${prefix}/bin/samfov sim ${cwd}/short.yaml --out ${cwd}/sim --quiet)
if(NOT EXISTS ${cwd}/sim/fig.png OR NOT EXISTS ${cwd}/sim/summary.json)
  message(FATAL_ERROR "samfov sim wrote no fig.png (the installed tools/plot_sim.py):\n${out}")
endif()
set(ENV{SAMFOV_DATA_DIR} ${cwd}/no-such-folder)
execute_process(COMMAND ${prefix}/bin/samfov model WORKING_DIRECTORY ${cwd}
  RESULT_VARIABLE result OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(result EQUAL 0)
  message(FATAL_ERROR "a bogus SAMFOV_DATA_DIR: samfov model exited 0")
endif()
require_text("${stderr}" "SAMFOV_DATA_DIR: '${cwd}/no-such-folder' has no models/"
  "a bogus SAMFOV_DATA_DIR")
message(STATUS "a bogus SAMFOV_DATA_DIR: exit ${result}: ${stderr}")
execute_process(COMMAND ${WORK_DIR}/consumer/examples/load_model WORKING_DIRECTORY ${cwd}
  RESULT_VARIABLE result OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(result EQUAL 0)
  message(FATAL_ERROR "a bogus SAMFOV_DATA_DIR: load_model exited 0")
endif()
require_text("${stderr}" "SAMFOV_DATA_DIR: '${cwd}/no-such-folder' has no models/"
  "a bogus SAMFOV_DATA_DIR, load_model")
unset(ENV{SAMFOV_DATA_DIR})
step("the installed CLI uses ${data}")

# 5. a moved install
file(RENAME ${prefix} ${WORK_DIR}/moved)
run("moved samfov model" ${WORK_DIR}/moved/bin/samfov model)
require_text("${out}" "from ${WORK_DIR}/moved/share/samfov/models/sam.urdf"
  "the moved samfov model did not read its own data folder")
file(REMOVE_RECURSE ${cwd})
step("the moved install uses its own data folder; done")
