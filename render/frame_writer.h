// Writes the PNG frames of one run into a folder with the view box, colour limits and (3-D)
// camera placement fixed across all of them: the first frame fixes them (or they come from the
// configuration, or from the folder's view.json when continuing), later frames reuse them.
#pragma once

#include "core/config/run_config.h"
#include "core/run/frame_data.h"
#include "render/font.h"
#include "render/frame_spec.h"
#include "render/frame_state.h"
#include "render/png_io.h"
#include "render/renderer.h"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace sphdrop::render {

/// "frame_00042.png": five digits or more, so that ffmpeg's frame_%05d.png pattern reads them.
std::string frame_file_name(long index);

/// The folder's state file.
inline std::filesystem::path frame_state_path(const std::filesystem::path& frames_dir) {
  return frames_dir / "view.json";
}

class FrameWriter {
 public:
  /// When a view.json already in the folder is reused. WhenResuming: only if the first frame
  /// written comes after the frame it was fitted to (a resumed run), so a fresh run in an old
  /// folder fits its own view. Always: for re-rendering a finished run. Never: fit anew.
  enum class Reuse { WhenResuming, Always, Never };

  /// Checks the options now (std::invalid_argument naming the key) and loads the font
  /// (std::runtime_error if missing). No graphics context is made until the first write, so
  /// the writer may be created in one thread and used in another. A null renderer means an
  /// OsmesaRenderer with default options.
  FrameWriter(const FrameOptions& options, std::filesystem::path frames_dir,
              Reuse reuse = Reuse::WhenResuming, std::unique_ptr<Renderer> renderer = nullptr);
  ~FrameWriter();

  /// The caption on the right of every frame's title band (the kernel settings of the run).
  void set_caption(std::string caption) { caption_ = std::move(caption); }

  /// Paints `frame` and writes frames_dir/frame_file_name(index), with tEXt metadata
  /// (Software, Time, Step, View, Style, Limits). Returns the path written.
  std::filesystem::path write(const FrameData& frame, long index);

  /// The spec in use (after the first write).
  const std::optional<FrameSpec>& spec() const { return spec_; }

 private:
  void settle(const FrameData& first);

  FrameOptions options_;
  std::filesystem::path dir_;
  Reuse reuse_;
  std::unique_ptr<Renderer> renderer_;
  Font font_;
  std::string caption_;
  std::optional<FrameSpec> spec_;
};

/// Frame PNG metadata for a frame painted with `spec`.
PngText frame_metadata(const FrameSpec& spec, const FrameData& frame);

}  // namespace sphdrop::render
