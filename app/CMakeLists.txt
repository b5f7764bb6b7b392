add_executable(sphdrop main.cpp cmd_run.cpp cmd_analyze.cpp cmd_render.cpp cmd_movie.cpp cmd_sweep.cpp cmd_serve.cpp cmd_worker.cpp
  node_roles.cpp self_analyze.cpp)
target_link_libraries(sphdrop PRIVATE sphdrop_core sphdrop_render sphdrop_sweep sphdrop_server)
sphdrop_precompile(sphdrop <nlohmann/json.hpp> <string> <filesystem> <cstdio>)
install(TARGETS sphdrop RUNTIME DESTINATION bin)
