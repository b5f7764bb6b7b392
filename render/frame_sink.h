// The run driver's frame hook: PNG frames into OUT/frames/ while a run goes, energy.png and
// shape.png (and movie.mp4) into OUT/ when it ends. Frames are painted on the sink's own thread from a copy of
// the frame data, so the simulation does not wait for them (at most two frames queue up; a
// third frame() waits for the drawing thread) where a core is free beside the run's OpenMP
// threads; where they take every core, frame() waits until its frame is written.
#pragma once

#include "core/config/run_config.h"
#include "core/run/run_driver.h"

#include <memory>

namespace sphdrop::render {

/// The frame index of a frame at `step`: step / frame_every, rounded up (so a last frame off
/// the frame_every grid gets the next number); 0 when frame_every is 0 (last frame only).
long frame_index(long step, long frame_every);

/// A sink writing OUT/frames/frame_NNNNN.png (NNNNN = frame_index(step, output.frame_every))
/// with the view box, colour limits and camera fixed for the run (persisted in
/// OUT/frames/view.json, reused by a resumed run), each captioned with the run's kernel
/// settings, and at finish() OUT/energy.png and OUT/shape.png from OUT/energy.csv and, when output.movie, OUT/movie.mp4 from the frames
/// (render/movie.h; the movie's summary, or why there is none, is the sink's note). Returns
/// nullptr when output.frames is false. Checks the frame options and loads the font now (throws
/// std::invalid_argument naming the key / std::runtime_error).
///
/// Threads: frame() copies the frame and returns (once the frame is written when the calling
/// thread's OpenMP team takes every core of the process: core_beside_team()); a drawing thread,
/// started at the first frame, owns the OSMesa context and writes the files in order. An error
/// there is thrown by the next frame() or by finish(), which also waits for every queued frame. Destroying the
/// sink (a stopped or failed run) writes the frames already queued, then ends the thread.
std::unique_ptr<FrameSink> make_frame_sink(const RunConfig& config);

}  // namespace sphdrop::render
