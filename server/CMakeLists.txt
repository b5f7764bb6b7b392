# server: the HTTP API (OGC API - Processes) in front of sphdrop_jobs. cpp-httplib on Debian is a
# compiled library with only a pkg-config file; its Cflags (-DCPPHTTPLIB_OPENSSL_SUPPORT ...)
# change struct layouts and must be on every compile line that includes httplib.h (ABI).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(sphdrop_server
  auth.cpp
  documents.cpp
  http_server.cpp
)
target_link_libraries(sphdrop_server PUBLIC sphdrop_jobs PkgConfig::HTTPLIB)
add_library(sphdrop::server ALIAS sphdrop_server)
