# server: the HTTP API (OGC API - Processes) in front of sphdrop_jobs. cpp-httplib on Debian is a
# compiled library with only a pkg-config file; its Cflags (-DCPPHTTPLIB_OPENSSL_SUPPORT ...)
# change struct layouts and must be on every compile line that includes httplib.h (ABI).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The pages' script and style sheet, compiled in (reconfigured when they change).
set(page_assets ${CMAKE_CURRENT_SOURCE_DIR}/static/sphdrop.js ${CMAKE_CURRENT_SOURCE_DIR}/static/sphdrop.css)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${page_assets})
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/static/sphdrop.js SPHDROP_PAGE_SCRIPT)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/static/sphdrop.css SPHDROP_PAGE_STYLE)
configure_file(static_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/static_assets.cpp @ONLY)

add_library(sphdrop_server
  api_context.cpp
  auth.cpp
  callbacks.cpp
  connection_stream.cpp
  documents.cpp
  guarded_server.cpp
  http_server.cpp
  http_util.cpp
  input_schema.cpp
  json_body.cpp
  metrics.cpp
  openapi.cpp
  request_gate.cpp
  route_table.cpp
  routes_archive.cpp
  routes_downloads.cpp
  routes_jobs.cpp
  routes_processes.cpp
  routes_service.cpp
  sweep_documents.cpp
  html.cpp
  pages.cpp
  routes_pages.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/static_assets.cpp
)
target_link_libraries(sphdrop_server PUBLIC sphdrop_jobs PkgConfig::HTTPLIB)
add_library(sphdrop::server ALIAS sphdrop_server)
sphdrop_precompile(sphdrop_server <nlohmann/json.hpp> <httplib.h> <string> <vector> <functional>
  <filesystem> <map> <optional>)
