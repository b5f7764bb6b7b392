# server: the HTTP API (OGC API - Processes) in front of sphdrop_jobs. cpp-httplib on Debian is a
# compiled library with only a pkg-config file; its Cflags (-DCPPHTTPLIB_OPENSSL_SUPPORT ...)
# change struct layouts and must be on every compile line that includes httplib.h (ABI).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(sphdrop_server
  api_context.cpp
  auth.cpp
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
  routes_downloads.cpp
  routes_jobs.cpp
  routes_processes.cpp
  routes_service.cpp
)
target_link_libraries(sphdrop_server PUBLIC sphdrop_jobs PkgConfig::HTTPLIB)
add_library(sphdrop::server ALIAS sphdrop_server)
