# jobs module: see issue notes; placeholder target until it lands
add_library(sphdrop_jobs INTERFACE)
target_link_libraries(sphdrop_jobs INTERFACE sphdrop_core)
