# Tests of the render module (tests mirror render/: one file per source file).
add_library(sphdrop_render_test_support STATIC support.cpp)
target_link_libraries(sphdrop_render_test_support PUBLIC sphdrop_render)
target_compile_definitions(sphdrop_render_test_support PRIVATE
  SPHDROP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

set(render_tests
  image
  png_io
  colormap
  font
  ticks
  view_box
  osmesa_renderer
  frame_layout
  frame_spec
  frame_painter
  frame_state
  frame_writer
  frame_sink
  energy_table
  line_plot
  run_plots
  run_directory
  sheet
  rerender
)
foreach(name IN LISTS render_tests)
  sphdrop_add_test(render_${name}_test SOURCES ${name}_test.cpp
    LIBS sphdrop_render sphdrop_render_test_support Threads::Threads LABELS render)
endforeach()

# The single-sample fallback on a driver without multisampling (softpipe: GL_MAX_SAMPLES = 1).
add_test(NAME render_osmesa_renderer_softpipe
  COMMAND render_osmesa_renderer_test "a disc lands at its pixel with its radius and colour")
set_tests_properties(render_osmesa_renderer_softpipe PROPERTIES
  ENVIRONMENT "GALLIUM_DRIVER=softpipe" LABELS render)
