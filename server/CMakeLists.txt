# server module: see issue notes; placeholder target until it lands
add_library(sphdrop_server INTERFACE)
target_link_libraries(sphdrop_server INTERFACE sphdrop_core)
