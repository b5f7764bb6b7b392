# sphdrop_sweep: parameter studies (a sweep document, its points, summary.csv and the combined
# sheet) shared by `sphdrop sweep` and the service's sph-drop-sweep process.
add_library(sphdrop_sweep
  sweep_spec.cpp
  summary.cpp
  sweep_sheet.cpp
  local_sweep.cpp
)
target_link_libraries(sphdrop_sweep PUBLIC sphdrop_core sphdrop_render)
add_library(sphdrop::sweep ALIAS sphdrop_sweep)
