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
