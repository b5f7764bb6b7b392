// `sphdrop movie RUN_DIR [--fps N] [--style field --color-by temperature] ...`: argument parsing
// only; the work is in render/movie.h.
#include "app/commands.h"

#include "core/config/schema.h"
#include "render/movie.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sphdrop::cli {
namespace {

constexpr const char* kMovieHelp =
    "usage: sphdrop movie RUN_DIR [--fps N] [--out FILE.mp4] [--style paper|field]\n"
    "                     [--color-by QUANTITY] [--colormap NAME] [--width PX] [--height PX]\n"
    "                     [--set output.frame.KEY=VALUE]... [--rerender]\n"
    "Encodes a run's frames into an H.264 MP4 (yuv420p, streamable) with the ffmpeg program.\n"
    "With frame options (or --rerender, or a run without frames) the frames are first drawn\n"
    "again from the particle snapshots, as `sphdrop render` does, into a temporary folder; the\n"
    "run's own frames are left as they are.\n"
    "  --fps N          frames per second (default: the run's output.movie_fps)\n"
    "  --out FILE       default RUN_DIR/movie.mp4, or RUN_DIR/movie-STYLE[-QUANTITY].mp4 when\n"
    "                   re-rendered with options\n"
    "  --style, --color-by, --colormap, --width, --height\n"
    "                   short for --set output.frame.style=..., color_by, colormap, width, height\n"
    "  --set KEY=VALUE  any output.frame.* option (repeatable)\n"
    "  --rerender       draw the frames again even without options\n"
    "Exit status: 0 movie written, 1 no movie (the reason is printed), 2 bad arguments.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string value_of(int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " needs a value");
  return argv[++i];
}

int parse_fps(const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > 120)
    throw UsageError("--fps: '" + text + "' must be an integer 1..120");
  return static_cast<int>(v);
}

render::RunMovieRequest parse(int argc, char** argv) {
  render::RunMovieRequest request;
  const struct {
    const char* option;
    const char* key;
  } shorthands[] = {{"--style", "style"},       {"--color-by", "color_by"}, {"--colormap", "colormap"},
                    {"--width", "width"},       {"--height", "height"}};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    bool shorthand = false;
    for (const auto& s : shorthands)
      if (arg == s.option) {
        request.overrides.push_back(std::string("output.frame.") + s.key + "=" + value_of(argc, argv, i));
        shorthand = true;
      }
    if (shorthand) continue;
    if (arg == "--fps") request.fps = parse_fps(value_of(argc, argv, i));
    else if (arg == "--out") request.out = value_of(argc, argv, i);
    else if (arg == "--set") request.overrides.push_back(value_of(argc, argv, i));
    else if (arg == "--rerender") request.rerender = true;
    else if (arg.rfind("--", 0) == 0) throw UsageError("unknown option " + arg);
    else if (request.run.empty()) request.run = arg;
    else throw UsageError("one run folder expected, got also '" + arg + "'");
  }
  if (request.run.empty()) throw UsageError("no run folder given");
  return request;
}

}  // namespace

int cmd_movie(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return std::fputs(kMovieHelp, stdout), 0;
  try {
    const render::RunMovieRequest request = parse(argc, argv);
    const bool tty = isatty(fileno(stderr));
    const auto result = render::make_run_movie(request, [tty](size_t done, size_t total) {
      if (!tty) return;
      std::fprintf(stderr, "\rsphdrop movie: drawing frame %zu/%zu", done, total);
      if (done == total) std::fputc('\n', stderr);
    });
    if (!result.made) {
      std::fprintf(stderr, "sphdrop movie: %s\n", result.summary().c_str());
      return 1;
    }
    std::printf("%s (%s)\n", result.file.string().c_str(), result.details().c_str());
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sphdrop movie: %s (see sphdrop movie --help)\n", e.what());
    return 2;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "sphdrop movie: invalid option: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sphdrop movie: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop movie: %s\n", e.what());
    return 1;
  }
}

}  // namespace sphdrop::cli
