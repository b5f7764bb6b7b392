// The run driver's frame hook: PNG frames into OUT/frames/ while a run goes, energy.png,
// shape.png and movie.mp4 into OUT/ when it ends.
#pragma once

#include "core/config/run_config.h"
#include "core/run/run_driver.h"

#include <memory>

namespace sphdrop::render {

/// The frame index of a frame at `step`: step / frame_every, rounded up (so a last frame off
/// the frame_every grid gets the next number); 0 when frame_every is 0 (last frame only).
long frame_index(long step, long frame_every);

/// A sink writing OUT/frames/frame_NNNNN.png (NNNNN = frame_index(step, output.frame_every))
/// with the view box and colour limits fixed for the run (persisted in OUT/frames/view.json,
/// reused by a resumed run), and at finish() OUT/energy.png and OUT/shape.png from
/// OUT/energy.csv and, when output.movie, OUT/movie.mp4 from the frames (render/movie.h; the
/// movie's summary, or why there is none, is the sink's note). Returns nullptr when
/// output.frames is false. Checks the frame options and loads the font now (throws std::invalid_argument naming the key / std::runtime_error); the
/// OSMesa context is created by the first frame() in the thread that calls it, and the sink
/// must then stay on that thread.
std::unique_ptr<FrameSink> make_frame_sink(const RunConfig& config);

}  // namespace sphdrop::render
