# The operator page in a real browser (headless Chromium through chromedriver): operator_page.py
# starts operator_page_demo, loads the page, checks both streams and the state table, holds
# Space+W and reads the demo's input CSV. Skipped (exit 77) without chromium or chromedriver.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
add_executable(operator_page_demo operator_page_demo.cpp)
target_link_libraries(operator_page_demo PRIVATE samfov::operator_web nlohmann_json::nlohmann_json
  ${OpenCV_LIBS})
set_target_properties(operator_page_demo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
samfov_warnings(operator_page_demo)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME browser.operator_page
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/operator_page.py
          --demo $<TARGET_FILE:operator_page_demo> --out ${CMAKE_CURRENT_BINARY_DIR}/operator_page)
set_tests_properties(browser.operator_page PROPERTIES LABELS "browser;integration" TIMEOUT 180
  SKIP_RETURN_CODE 77)

# End to end against the real loop: teleop_page.py starts `samfov teleop` on peg_in_hole.yaml
# (real time, --http on a free port), checks both rendered streams and the live state, holds
# Space+W for ~2 s and checks in the run's log.csv that the tool moved and then came to rest.
# RUN_SERIAL: the 1 kHz loop runs against the wall clock and must not share the cores with
# another test. ~30 s.
add_test(NAME browser.teleop_page
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/teleop_page.py
          --samfov $<TARGET_FILE:samfov> --out ${CMAKE_CURRENT_BINARY_DIR}/teleop_page)
set_tests_properties(browser.teleop_page PROPERTIES LABELS "browser;integration" TIMEOUT 240
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
