#include "render/movie.h"

#include "render/child_process.h"
#include "render/rerender.h"
#include "render/run_directory.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>

namespace sphdrop::render {
namespace fs = std::filesystem;

namespace {

bool is_frame_file(const std::string& name) {
  const std::size_t prefix = 6, suffix = 4;  // "frame_", ".png"
  if (name.size() <= prefix + suffix || name.rfind("frame_", 0) != 0 ||
      name.compare(name.size() - suffix, suffix, ".png") != 0)
    return false;
  return std::all_of(name.begin() + prefix, name.end() - suffix,
                     [](unsigned char c) { return std::isdigit(c) != 0; });
}

MovieResult no_movie(std::string reason) {
  MovieResult r;
  r.reason = std::move(reason);
  return r;
}

std::string missing_program(const std::string& ffmpeg) {
  return "the program '" + ffmpeg + "' was not found" +
         (ffmpeg.find('/') == std::string::npos ? " on PATH" : "") + " (Debian package ffmpeg)";
}

std::string megabytes(std::uintmax_t bytes) {
  char buffer[32];
  if (bytes < 1024 * 1024) std::snprintf(buffer, sizeof buffer, "%.0f kB", bytes / 1024.0);
  else std::snprintf(buffer, sizeof buffer, "%.1f MB", bytes / (1024.0 * 1024.0));
  return buffer;
}

}  // namespace

std::string MovieResult::details() const {
  if (!made) return reason;
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%zu frames at %d fps, %s, encoded in %.1f s", frames, fps,
                megabytes(bytes).c_str(), encode_seconds);
  return buffer;
}

std::string MovieResult::summary() const {
  return made ? file.filename().string() + ": " + details() : "no movie: " + reason;
}

std::vector<fs::path> list_frames(const fs::path& frames_dir) {
  std::vector<fs::path> frames;
  std::error_code ec;
  if (!fs::is_directory(frames_dir, ec)) return frames;
  for (const auto& entry : fs::directory_iterator(frames_dir, ec))
    if (entry.is_regular_file(ec) && is_frame_file(entry.path().filename().string()))
      frames.push_back(entry.path());
  std::sort(frames.begin(), frames.end());
  return frames;
}

std::vector<std::string> ffmpeg_arguments(int fps, const fs::path& out) {
  return {"-hide_banner", "-nostdin", "-loglevel", "error", "-y",
          // input: every frame_*.png of the working directory, in name order, at `fps`
          "-framerate", std::to_string(fps), "-pattern_type", "glob", "-i", "frame_[0-9]*.png",
          // H.264 needs even sizes for 4:2:0; pad on the frames' white background
          "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white",
          // veryfast at crf 20: half the CPU of the default medium/23 at a better PSNR
          // (38.7 vs 37.7 dB on the paper's frames, 30 % larger; bench/movie_encode.sh)
          "-c:v", "libx264", "-preset", "veryfast", "-crf", "20",
          "-pix_fmt", "yuv420p", "-movflags", "+faststart",
          "-f", "mp4", out.string()};
}

MovieResult encode_movie(const fs::path& frames_dir, const fs::path& out, const MovieOptions& options) {
  if (options.fps < 1 || options.fps > 120)
    throw std::invalid_argument("fps: " + std::to_string(options.fps) + " must be 1..120");
  const auto frames = list_frames(frames_dir);
  if (frames.empty()) return no_movie("no frame_*.png in " + frames_dir.filename().string());
  const std::string program = find_program(options.ffmpeg);
  if (program.empty()) return no_movie(missing_program(options.ffmpeg));

  const fs::path target = fs::absolute(out);
  const fs::path partial = target.string() + ".tmp";
  const fs::path log = target.parent_path() / ("." + target.filename().string() + ".ffmpeg-log");
  ChildRequest request;
  request.argv.push_back(program);
  for (auto& a : ffmpeg_arguments(options.fps, partial)) request.argv.push_back(std::move(a));
  request.working_dir = fs::absolute(frames_dir);
  request.stderr_file = log;
  request.timeout_seconds =
      options.timeout_seconds > 0 ? options.timeout_seconds : 60.0 + 2.0 * double(frames.size());
  const ChildResult child = run_child(request);

  std::error_code ec;
  MovieResult result;
  result.frames = frames.size();
  result.fps = options.fps;
  result.encode_seconds = child.seconds;
  if (!child.succeeded() || !fs::is_regular_file(partial, ec) || fs::file_size(partial, ec) == 0) {
    const std::string said = tail_of_file(log);
    result.reason = "ffmpeg " + child.describe(request.timeout_seconds) +
                    (said.empty() ? "" : ": " + said);
    fs::remove(partial, ec);
    fs::remove(log, ec);
    return result;
  }
  fs::remove(log, ec);
  fs::rename(partial, target, ec);
  if (ec) {
    result.reason = "cannot rename the movie into place: " + ec.message();
    fs::remove(partial, ec);
    return result;
  }
  result.made = true;
  result.file = target;
  result.bytes = fs::file_size(target, ec);
  return result;
}

fs::path default_movie_path(const RunMovieRequest& request, const std::string& style,
                            const std::string& color_by) {
  if (!request.out.empty()) return request.out;
  if (request.overrides.empty()) return request.run / "movie.mp4";
  return request.run / ("movie-" + style + (style == "field" ? "-" + color_by : "") + ".mp4");
}

namespace {

/// A folder removed with everything in it when the object goes.
struct ScratchFolder {
  fs::path path;
  explicit ScratchFolder(fs::path p) : path(std::move(p)) {
    std::error_code ec;
    fs::remove_all(path, ec);
    fs::create_directories(path);
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
};

int run_fps(const RunDirectory& run) {
  const auto pointer = config::json::json_pointer("/output/movie_fps");
  return run.config().contains(pointer) && run.config().at(pointer).is_number_integer()
             ? run.config().at(pointer).get<int>()
             : 10;
}

}  // namespace

MovieResult make_run_movie(const RunMovieRequest& request,
                           const std::function<void(size_t, size_t)>& progress) {
  const RunDirectory run = RunDirectory::open(request.run);
  const RunConfig config = frame_config(run, request.overrides);  // checks the overrides now
  MovieOptions options;
  options.fps = request.fps > 0 ? request.fps : run_fps(run);
  options.ffmpeg = request.ffmpeg;
  if (options.fps < 1 || options.fps > 120)
    throw std::invalid_argument("--fps: " + std::to_string(options.fps) + " must be 1..120");
  const fs::path out = default_movie_path(request, config.output.frame.style, config.output.frame.color_by);
  const bool own_frames = !request.rerender && request.overrides.empty() &&
                          !list_frames(request.run / "frames").empty();
  if (own_frames) return encode_movie(request.run / "frames", out, options);
  if (find_program(options.ffmpeg).empty()) return no_movie(missing_program(options.ffmpeg));

  ScratchFolder frames(request.run / (".movie-frames-" + std::to_string(::getpid())));
  RerenderRequest rerender;
  rerender.run = request.run;
  rerender.overrides = request.overrides;
  rerender.frames_dir = frames.path;
  rerender_frames(rerender, progress);
  return encode_movie(frames.path, out, options);
}

}  // namespace sphdrop::render
