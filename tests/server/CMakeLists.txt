# End-to-end tests of the service over real HTTP on 127.0.0.1 (random free ports).
sphdrop_add_test(test_server SOURCES test_http_api.cpp test_http_errors.cpp test_http_load.cpp
  LIBS sphdrop_server sphdrop_render LABELS server)
