# sphdrop_render: off-screen frames (OSMesa), text (FreeType), PNG (libpng), plots and sheets.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)

set(SPHDROP_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH
  "TrueType font for frame and plot labels (Debian package fonts-dejavu-core)")
if(NOT EXISTS "${SPHDROP_FONT}")
  message(FATAL_ERROR "sphdrop_render: font ${SPHDROP_FONT} not found; install fonts-dejavu-core "
    "(apt-get install fonts-dejavu-core) or set -DSPHDROP_FONT=/path/to/font.ttf")
endif()

add_library(sphdrop_render
  image.cpp
  png_io.cpp
  colormap.cpp
  colormap_data.cpp
  font.cpp
  ticks.cpp
  view_box.cpp
  camera.cpp
  renderer.cpp
  osmesa_renderer.cpp
  raster.cpp
  canvas.cpp
  svg_canvas.cpp
  axes.cpp
  frame_layout.cpp
  frame_spec.cpp
  view3d.cpp
  overlays.cpp
  frame_painter.cpp
  frame_state.cpp
  frame_writer.cpp
  line_plot.cpp
  run_plots.cpp
  frame_sink.cpp
  run_directory.cpp
  sheet.cpp
  rerender.cpp
  child_process.cpp
  movie.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(sphdrop_render PUBLIC sphdrop_core Threads::Threads
  PRIVATE PkgConfig::OSMESA PNG::PNG Freetype::Freetype)
target_compile_definitions(sphdrop_render PRIVATE SPHDROP_FONT_PATH="${SPHDROP_FONT}")
add_library(sphdrop::render ALIAS sphdrop_render)
sphdrop_precompile(sphdrop_render <nlohmann/json.hpp> <string> <vector> <cmath> <algorithm>
  <stdexcept> <filesystem>)
