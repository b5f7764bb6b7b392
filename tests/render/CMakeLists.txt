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
  camera
  raster
  osmesa_renderer
  view3d
  overlays
  frame_layout
  frame_spec
  frame_painter
  frame_state
  frame_writer
  frame_sink
  line_plot
  run_plots
  run_directory
  sheet
  rerender
  child_process
  movie
)
foreach(name IN LISTS render_tests)
  sphdrop_add_test(render_${name}_test SOURCES ${name}_test.cpp
    LIBS sphdrop_render sphdrop_render_test_support Threads::Threads LABELS render)
endforeach()

# SVG output, read back with a real XML parser (expat, Debian libexpat1-dev: test-only).
pkg_check_modules(EXPAT REQUIRED IMPORTED_TARGET expat)
sphdrop_add_test(render_svg_canvas_test SOURCES svg_canvas_test.cpp
  LIBS sphdrop_render sphdrop_render_test_support PkgConfig::EXPAT LABELS render)

# The single-sample fallback on a driver without multisampling (softpipe: GL_MAX_SAMPLES = 1).
add_test(NAME render_osmesa_renderer_softpipe
  COMMAND render_osmesa_renderer_test "a disc lands at its pixel with its radius and colour")
set_tests_properties(render_osmesa_renderer_softpipe PROPERTIES
  ENVIRONMENT "GALLIUM_DRIVER=softpipe" LABELS render)

# The commands (sphdrop sheet / plot / render) end to end on synthetic run folders: exit codes
# and one-line errors naming the problem. Only where the executable is part of the build.
if(TARGET sphdrop)
  add_executable(render_make_synthetic_run make_synthetic_run.cpp)
  target_link_libraries(render_make_synthetic_run PRIVATE sphdrop_render_test_support)
  set(cli_dir ${CMAKE_CURRENT_BINARY_DIR}/tmp/cli)
  add_test(NAME render_cli_setup COMMAND ${CMAKE_COMMAND} -E rm -rf ${cli_dir})
  add_test(NAME render_cli_runs COMMAND render_make_synthetic_run ${cli_dir} 4)
  set_tests_properties(render_cli_setup PROPERTIES FIXTURES_SETUP render_cli_clean LABELS render)
  set_tests_properties(render_cli_runs PROPERTIES FIXTURES_SETUP render_cli
    FIXTURES_REQUIRED render_cli_clean LABELS render)
  # sphdrop_cli_test(NAME "ARGS" REGEX): runs `sphdrop ARGS`, its output plus "rc=N" must match.
  function(sphdrop_cli_test name args regex)
    add_test(NAME render_cli_${name}
      COMMAND sh -c "\"$<TARGET_FILE:sphdrop>\" ${args} 2>&1; echo rc=$?")
    set_tests_properties(render_cli_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}"
      FIXTURES_REQUIRED render_cli LABELS render)
  endfunction()
  set(r ${cli_dir})
  sphdrop_cli_test(render_help "render --help" "usage: sphdrop render.*rc=0")
  sphdrop_cli_test(sheet_help "sheet --help" "usage: sphdrop sheet.*rc=0")
  sphdrop_cli_test(plot_help "plot --help" "usage: sphdrop plot.*rc=0")
  sphdrop_cli_test(render_field "render ${r}/run1 --set output.frame.style=field --set output.frame.width=300 --set output.frame.height=300 && ls ${r}/run1/frames"
    "5 frames in.*frame_00004.png.*view.json")
  sphdrop_cli_test(render_bad_colormap "render ${r}/run0 --set output.frame.colormap=jet"
    "^sphdrop render: invalid option: /output/frame/colormap: [^\n]*\nrc=2\n$")
  sphdrop_cli_test(render_bad_width "render ${r}/run0 --set output.frame.width=100000"
    "^sphdrop render: invalid option: /output/frame/width: [^\n]*\nrc=2\n$")
  sphdrop_cli_test(render_not_frame_key "render ${r}/run0 --set kernel.adke.k=2"
    "/kernel/adke/k: --set: only output.frame.*rc=2")
  sphdrop_cli_test(render_missing_field "render ${r}/run0 --set output.frame.style=field --set output.frame.color_by=pressure"
    "^sphdrop render: output.frame.color_by: [^\n]*pressure[^\n]*\nrc=2\n$")
  sphdrop_cli_test(render_no_run "render ${r}/nothing" "^sphdrop render: [^\n]*nothing: not a run folder[^\n]*\nrc=1\n$")
  sphdrop_cli_test(render_bad_option "render ${r}/run0 --frobnicate" "unknown option --frobnicate.*rc=2")
  sphdrop_cli_test(sheet_fig1 "sheet ${r}/run0 ${r}/run1 ${r}/run2 ${r}/run3 --panel 200 --out ${r}/fig1.png"
    "fig1.png\nrc=0")
  sphdrop_cli_test(sheet_fig2 "sheet ${r}/run2 --layout fig2 --times 0,20,45 --panel 200 --out ${r}/fig2.png"
    "fig2.png\nrc=0")
  sphdrop_cli_test(sheet_fig2_two_runs "sheet ${r}/run0 ${r}/run1 --layout fig2 --out ${r}/x.png"
    "^sphdrop sheet: --layout fig2: takes one run folder, got 2\nrc=2\n$")
  sphdrop_cli_test(sheet_bad_times "sheet ${r}/run0 --layout fig2 --times 1,x --out ${r}/x.png"
    "^sphdrop sheet: --times: 'x' is not a time[^\n]*\nrc=2\n$")
  sphdrop_cli_test(sheet_no_out "sheet ${r}/run0" "--out FILE.png is required.*rc=2")
  sphdrop_cli_test(movie_help "movie --help" "usage: sphdrop movie.*rc=0")
  sphdrop_cli_test(movie_own "movie ${r}/run2 --fps 5" "run2/movie.mp4 \\(5 frames at 5 fps, [^\n]*\\)\nrc=0\n$")
  sphdrop_cli_test(movie_field "movie ${r}/run2 --style field --color-by temperature --width 200 --height 200 2>/dev/null"
    "run2/movie-field-temperature.mp4 \\(5 frames at 10 fps, [^\n]*\\)\nrc=0\n$")
  sphdrop_cli_test(movie_bad_fps "movie ${r}/run2 --fps 0" "^sphdrop movie: --fps: '0' must be an integer 1..120[^\n]*\nrc=2\n$")
  sphdrop_cli_test(movie_bad_key "movie ${r}/run2 --set time.steps=3" "/time/steps: --set: only output.frame.*rc=2")
  add_test(NAME render_cli_movie_no_ffmpeg COMMAND /usr/bin/env PATH=/nonexistent /bin/sh -c
    "\"$<TARGET_FILE:sphdrop>\" movie ${r}/run2 2>&1; echo rc=$?")
  set_tests_properties(render_cli_movie_no_ffmpeg PROPERTIES FIXTURES_REQUIRED render_cli LABELS render
    PASS_REGULAR_EXPRESSION "^sphdrop movie: no movie: the program 'ffmpeg' was not found on PATH[^\n]*\nrc=1\n$")
  sphdrop_cli_test(plot_run "plot ${r}/run3" "run3/energy.png\n[^\n]*run3/shape.png\nrc=0")
  sphdrop_cli_test(plot_svg_mm "plot ${r}/run3 --svg --width-mm 85 --dpi 200 --out ${r}/plots"
    "plots/energy.png\n[^\n]*plots/energy.svg\n[^\n]*plots/shape.png\n[^\n]*plots/shape.svg\nrc=0")
  sphdrop_cli_test(plot_bad_dpi "plot ${r}/run3 --dpi 5" "^sphdrop plot: --dpi: must be 50..2400[^\n]*\nrc=2\n$")
  sphdrop_cli_test(plot_bad_width "plot ${r}/run3 --width-mm abc" "^sphdrop plot: --width-mm: 'abc' is not a number[^\n]*\nrc=2\n$")
  sphdrop_cli_test(sheet_svg_mm "sheet ${r}/run0 ${r}/run1 --width-mm 120 --out ${r}/fig1.svg && head -c 300 ${r}/fig1.svg"
    "fig1.svg\n<\\?xml[^\n]*\n<svg [^>]*width=\"120mm\"")
  sphdrop_cli_test(sheet_bad_width "sheet ${r}/run0 --width-mm 5 --out ${r}/x.png"
    "^sphdrop sheet: --width-mm: 5 must be 20..1000\nrc=2\n$")
  sphdrop_cli_test(sheet_3d "sheet ${r}/ball --layout fig2 --times 0,20 --panel 200 --out ${r}/ball.png"
    "ball.png\nrc=0")
  foreach(view slice lit half_cut)
    sphdrop_cli_test(render_3d_${view} "render ${r}/ball --set output.frame.view3d=${view} --set output.frame.width=200 --set output.frame.height=200 --out ${r}/ball_${view}"
      "3 frames in [^\n]*ball_${view}\nrc=0")
  endforeach()
  sphdrop_cli_test(render_overlays "render ${r}/run0 --set output.frame.overlay.velocity=true --set output.frame.overlay.ellipse=true --set output.frame.overlay.interface=true --set output.frame.overlay.smoothing_length=all --set output.frame.width=300 --set output.frame.height=300 --out ${r}/overlays"
    "5 frames in [^\n]*overlays\nrc=0")
  sphdrop_cli_test(render_bad_view3d "render ${r}/ball --set output.frame.view3d=xray"
    "^sphdrop render: invalid option: /output/frame/view3d: [^\n]*\nrc=2\n$")
  sphdrop_cli_test(render_bad_elevation "render ${r}/ball --set output.frame.camera.elevation=120"
    "^sphdrop render: invalid option: /output/frame/camera/elevation: [^\n]*\nrc=2\n$")
  sphdrop_cli_test(plot_no_csv "plot ${r}/nothing" "^sphdrop plot: [^\n]*energy.csv: cannot open[^\n]*\nrc=1\n$")
endif()
