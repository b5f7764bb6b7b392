# Parameter studies, shared by `sphdrop sweep` and the service's sph-drop-sweep process:
# sphdrop_sweep_plan (the sweep document and summary.csv; core only, used by jobs/) and
# sphdrop_sweep (the combined sheet and the local runner; with render/).
add_library(sphdrop_sweep_plan
  sweep_spec.cpp
  summary.cpp
  text_file.cpp
)
target_link_libraries(sphdrop_sweep_plan PUBLIC sphdrop_core)

add_library(sphdrop_sweep
  sweep_sheet.cpp
  local_sweep.cpp
)
target_link_libraries(sphdrop_sweep PUBLIC sphdrop_sweep_plan sphdrop_core sphdrop_render)
add_library(sphdrop::sweep ALIAS sphdrop_sweep)
