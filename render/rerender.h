// `sphdrop render DIR`: the frames of a run drawn again from its particle snapshots with other
// frame options, without rerunning the simulation.
#pragma once

#include "render/run_directory.h"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sphdrop::render {

struct RerenderRequest {
  std::filesystem::path run;
  std::vector<std::string> overrides;   // "output.frame.style=field", validated by the schema
  std::filesystem::path frames_dir;     // empty: RUN/frames
  bool refit = false;                   // ignore view.json: fit view and limits anew
};

struct RerenderResult {
  size_t frames = 0;
  size_t removed = 0;  // stale frame_*.png files deleted afterwards
  std::filesystem::path frames_dir;
};

/// Writes frame_00000.png, frame_00001.png, ... one per snapshot in time order, reusing the
/// folder's view.json (the run's when writing elsewhere) unless `refit`; afterwards removes
/// frame_*.png files of the folder it did not write, so the folder holds one consistent movie.
/// Throws config::ConfigError (bad --set, naming the key), std::invalid_argument (frame options
/// the renderer rejects) or std::runtime_error (unreadable run). `progress(done, total)` may
/// be empty.
RerenderResult rerender_frames(const RerenderRequest& request,
                               const std::function<void(size_t, size_t)>& progress = {});

}  // namespace sphdrop::render
