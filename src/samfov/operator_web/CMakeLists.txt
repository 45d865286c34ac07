# operator_web: the operator's web page and its HTTP server (operator_server.hpp). httplib
# (Debian's libcpp-httplib-dev, a shared library) and nlohmann_json stay private: no header of
# this module includes them. httplib is linked by its file path, so that an installed samfov's
# config needs nothing new for it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SAMFOV_HTTPLIB REQUIRED cpp-httplib>=0.11)
find_package(nlohmann_json REQUIRED)

# The page's files, embedded at build time ("<url path>|<file>").
set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(assets
  "/|${web}/index.html" "/operator.js|${web}/operator.js" "/operator.css|${web}/operator.css")
set(asset_files ${web}/index.html ${web}/operator.js ${web}/operator.css)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${assets}" -DOUT=${generated}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the operator page" VERBATIM)

samfov_add_module(operator_web
  SOURCES operator_server.cpp input_json.cpp ${generated}
  DEPS samfov::operator_input samfov::core
  PRIVATE_DEPS ${SAMFOV_HTTPLIB_LINK_LIBRARIES} nlohmann_json::nlohmann_json)
target_compile_options(samfov_operator_web PRIVATE ${SAMFOV_HTTPLIB_CFLAGS})
