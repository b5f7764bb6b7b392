# render module: see issue notes; placeholder target until it lands
add_library(sphdrop_render INTERFACE)
target_link_libraries(sphdrop_render INTERFACE sphdrop_core)
