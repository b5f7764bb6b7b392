// sphdrop sheet / plot / render: the render module's commands. Argument parsing only; the work
// is in render/ (sheet.h, run_plots.h, rerender.h).
#include "app/commands.h"

#include "core/config/schema.h"
#include "render/font.h"
#include "render/rerender.h"
#include "render/run_plots.h"
#include "render/sheet.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::cli {
namespace {

/// A usage error: reported as one line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr const char* kSheetHelp =
    "usage: sphdrop sheet RUN_DIR... --out FILE.png|FILE.svg [options]\n"
    "Composes figure sheets from run folders, as PNG or (by the file name) SVG with vector text.\n"
    "  --layout fig1|fig2  fig1 (default): one panel per run at its final snapshot, captioned\n"
    "                      \"D = 3, k = 0.9, \xCE\xB5 = 0.6\", two columns (2x2 for four runs);\n"
    "                      fig2: one run at several times, each panel labelled with its time;\n"
    "                      3-D runs get a slice and a lit panel per snapshot (output.frame.view3d)\n"
    "  --times t1,t2,...   fig2: times to show (the nearest snapshot each; default: six spread\n"
    "                      over the run; at most 24)\n"
    "  --panel PX          side of each square panel in pixels (100..4000, default 600)\n"
    "  --width-mm W        printed width of the sheet (20..1000 mm): panels follow, text is 7 pt\n"
    "  --dpi N             resolution (50..2400; default 300 with --width-mm), written in the file\n"
    "  --columns N         panels per row (default: 2 for fig1, about sqrt(n) for fig2)\n"
    "  --no-letters        no panel letters (a), (b), ...\n"
    "  --set KEY=VALUE     an output.frame.* option for all panels, e.g.\n"
    "                      --set output.frame.style=field (repeatable)\n";

constexpr const char* kPlotHelp =
    "usage: sphdrop plot RUN_DIR [--out DIR] [--width-mm W] [--dpi N] [--svg]\n"
    "Draws energy.png (thermal, cohesive and total energy against time; the deviation\n"
    "(E - E0)/KE_max on its own scale; kinetic energy on a log axis) and shape.png (aspect ratio\n"
    "a/b against time) from RUN_DIR/energy.csv, into RUN_DIR or DIR.\n"
    "  --width-mm W  printed width of each plot (20..1000 mm), text 7 pt\n"
    "  --dpi N       resolution (50..2400; default 300 with --width-mm), written in the files\n"
    "  --svg         also energy.svg and shape.svg (the same layout, vector text)\n";

constexpr const char* kRenderHelp =
    "usage: sphdrop render RUN_DIR [--set output.frame.KEY=VALUE]... [--out FRAMES_DIR] [--refit]\n"
    "Re-renders one frame per particle snapshot of a run (frame_00000.png, ... in snapshot\n"
    "order) without rerunning it. The view box and colour limits of RUN_DIR/frames/view.json are\n"
    "kept unless --refit or --set output.frame.view / limits; stale frame_*.png files in the\n"
    "frames folder are removed afterwards.\n"
    "  --set KEY=VALUE  e.g. output.frame.style=field, output.frame.color_by=temperature,\n"
    "                   output.frame.colormap=magma, output.frame.width=1200 (repeatable)\n"
    "  --out DIR        write the frames there instead of RUN_DIR/frames\n"
    "  --refit          fit the view box and colour limits anew from the first snapshot\n";

bool wants_help(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return true;
  return false;
}

/// The value after option argv[i]; advances i.
std::string value_of(int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " needs a value");
  return argv[++i];
}

int parse_int(const std::string& text, const char* option) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < -1000000 || v > 1000000)
    throw UsageError(std::string(option) + ": '" + text + "' is not an integer");
  return static_cast<int>(v);
}

double parse_number(const std::string& text, const char* option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError(std::string(option) + ": '" + text + "' is not a number");
  return v;
}

std::vector<double> parse_times(const std::string& text) {
  std::vector<double> times;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double t = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(t))
      throw UsageError("--times: '" + item + "' is not a time (expected t1,t2,...)");
    times.push_back(t);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return times;
}

/// Runs `body`, turning exceptions into one line on stderr and an exit code.
template <class Body>
int guarded(const char* command, Body&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sphdrop %s: %s (see sphdrop %s --help)\n", command, e.what(), command);
    return 2;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "sphdrop %s: invalid option: %s\n", command, e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sphdrop %s: %s\n", command, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop %s: %s\n", command, e.what());
    return 1;
  }
}

}  // namespace

int cmd_sheet(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(kSheetHelp, stdout), 0;
  return guarded("sheet", [&] {
    render::SheetRequest request;
    std::string out;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--out") out = value_of(argc, argv, i);
      else if (arg == "--layout") {
        const std::string layout = value_of(argc, argv, i);
        if (layout != "fig1" && layout != "fig2")
          throw UsageError("--layout: '" + layout + "' is not fig1 or fig2");
        request.layout = layout == "fig1" ? render::SheetLayout::Fig1 : render::SheetLayout::Fig2;
      } else if (arg == "--times") request.times = parse_times(value_of(argc, argv, i));
      else if (arg == "--panel") request.panel_px = parse_int(value_of(argc, argv, i), "--panel");
      else if (arg == "--columns") request.columns = parse_int(value_of(argc, argv, i), "--columns");
      else if (arg == "--width-mm") request.width_mm = parse_number(value_of(argc, argv, i), "--width-mm");
      else if (arg == "--dpi") request.dpi = parse_number(value_of(argc, argv, i), "--dpi");
      else if (arg == "--no-letters") request.letters = false;
      else if (arg == "--set") request.overrides.push_back(value_of(argc, argv, i));
      else if (arg.rfind("--", 0) == 0) throw UsageError("unknown option " + arg);
      else request.runs.push_back(arg);
    }
    if (request.runs.empty()) throw UsageError("no run folder given");
    if (out.empty()) throw UsageError("--out FILE.png is required");
    if (request.width_mm == 0 && request.dpi != 0 && !(request.dpi >= 50 && request.dpi <= 2400))
      throw UsageError("--dpi: must be 50..2400");
    render::write_sheet(request, out);
    std::printf("%s\n", out.c_str());
    return 0;
  });
}

int cmd_plot(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(kPlotHelp, stdout), 0;
  return guarded("plot", [&] {
    std::string dir;
    render::PlotOutput output;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--out") output.out_dir = value_of(argc, argv, i);
      else if (arg == "--width-mm") output.width_mm = parse_number(value_of(argc, argv, i), "--width-mm");
      else if (arg == "--dpi") output.dpi = parse_number(value_of(argc, argv, i), "--dpi");
      else if (arg == "--svg") output.svg = true;
      else if (arg.rfind("--", 0) == 0) throw UsageError("unknown option " + arg);
      else if (dir.empty()) dir = arg;
      else throw UsageError("one run folder expected, got also '" + arg + "'");
    }
    if (dir.empty()) throw UsageError("no run folder given");
    if (output.width_mm != 0 && !(output.width_mm >= 20 && output.width_mm <= 1000))
      throw UsageError("--width-mm: must be 20..1000");
    if (output.dpi != 0 && !(output.dpi >= 50 && output.dpi <= 2400))
      throw UsageError("--dpi: must be 50..2400");
    render::Font font;
    for (const auto& file : render::write_run_plots(dir, font, output))
      std::printf("%s\n", file.string().c_str());
    return 0;
  });
}

int cmd_render(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(kRenderHelp, stdout), 0;
  return guarded("render", [&] {
    render::RerenderRequest request;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--set") request.overrides.push_back(value_of(argc, argv, i));
      else if (arg == "--out") request.frames_dir = value_of(argc, argv, i);
      else if (arg == "--refit") request.refit = true;
      else if (arg.rfind("--", 0) == 0) throw UsageError("unknown option " + arg);
      else if (request.run.empty()) request.run = arg;
      else throw UsageError("one run folder expected, got also '" + arg + "'");
    }
    if (request.run.empty()) throw UsageError("no run folder given");
    const auto result = render::rerender_frames(request, [](size_t done, size_t total) {
      std::fprintf(stderr, "\rsphdrop render: frame %zu/%zu", done, total);
      if (done == total) std::fputc('\n', stderr);
    });
    std::printf("%zu frames in %s%s\n", result.frames, result.frames_dir.string().c_str(),
                result.removed ? (" (" + std::to_string(result.removed) + " stale removed)").c_str() : "");
    return 0;
  });
}

}  // namespace sphdrop::cli
