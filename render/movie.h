// Movies of a run: an H.264 MP4 (yuv420p, the index at the front for streaming, frame sizes
// padded to even numbers on white) made from a folder's frame_NNNNN.png files by Debian's
// `ffmpeg` program, started with a fixed argument list (render/child_process.h, no shell).
// A missing or failing ffmpeg is not an error of the run: the result says why there is no movie.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sphdrop::render {

struct MovieOptions {
  int fps = 10;                   // frames per second of the movie, 1..120
  std::string ffmpeg = "ffmpeg";  // program name (looked up in $PATH) or path
  double timeout_seconds = 0;     // 0: 60 s + 2 s per frame
};

struct MovieResult {
  bool made = false;
  std::string reason;  // why there is no movie (made == false)
  std::filesystem::path file;
  std::size_t frames = 0;
  int fps = 0;
  std::uintmax_t bytes = 0;
  double encode_seconds = 0;
  /// "131 frames at 10 fps, 1.2 MB, encoded in 3.1 s" (made) or the reason.
  std::string details() const;
  /// "movie.mp4: <details>" or "no movie: <reason>".
  std::string summary() const;
};

/// The frame_<digits>.png files of a folder, sorted by name (= by number: zero-padded).
std::vector<std::filesystem::path> list_frames(const std::filesystem::path& frames_dir);

/// ffmpeg's arguments after argv[0] for encoding the frame_*.png files of its working directory
/// into `out` (written as MP4 whatever its extension).
std::vector<std::string> ffmpeg_arguments(int fps, const std::filesystem::path& out);

/// Encodes the frames of `frames_dir` into `out` (through out + ".tmp", renamed when complete,
/// so a partial movie never appears). Throws std::invalid_argument for fps outside 1..120;
/// every other problem (no frames, no ffmpeg, ffmpeg failing or running over its time) comes
/// back as made == false with the reason, leaving no file behind.
MovieResult encode_movie(const std::filesystem::path& frames_dir, const std::filesystem::path& out,
                         const MovieOptions& options = {});

/// `sphdrop movie RUN_DIR`: a movie of a run, from its own frames or drawn again.
struct RunMovieRequest {
  std::filesystem::path run;
  std::vector<std::string> overrides;  // output.frame.* assignments: re-render with them
  bool rerender = false;               // re-render from the snapshots even without overrides
  int fps = 0;                         // 0: the run's output.movie_fps (10 when it has none)
  std::filesystem::path out;           // empty: see default_movie_name
  std::string ffmpeg = "ffmpeg";
};

/// RUN/movie.mp4 for the run's own frames; RUN/movie-<style>[-<color_by>].mp4 when re-rendered
/// with overrides, so the run's movie is not replaced.
std::filesystem::path default_movie_path(const RunMovieRequest& request, const std::string& style,
                                         const std::string& color_by);

/// Encodes the run's frames, or (with overrides, `rerender`, or a run without frames) first
/// re-renders its snapshots into a temporary folder inside the run (removed afterwards) and
/// encodes those. Throws what rerender_frames throws (bad options, unreadable run) and
/// std::invalid_argument for a bad fps; ffmpeg problems come back in the result.
MovieResult make_run_movie(const RunMovieRequest& request,
                           const std::function<void(size_t, size_t)>& progress = {});

}  // namespace sphdrop::render
