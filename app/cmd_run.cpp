// `sphdrop run CONFIG.json --out DIR [--set key.path=value ...] [--threads N] [--resume]`
// and `sphdrop schema [--markdown]`.
#include "app/commands.h"
#include "core/config/run_config.h"
#include "core/config/schema.h"
#include "core/run/run_driver.h"
#include "render/frame_sink.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace sphdrop::cli {

namespace {

const char* kRunHelp =
    "usage: sphdrop run CONFIG.json --out DIR [--set key.path=value ...] [--threads N]\n"
    "                   [--resume] [--quiet]\n\n"
    "Runs one simulation. CONFIG.json is a run configuration (see `sphdrop schema --markdown`\n"
    "or the README); keys left out take their defaults. Use `-` as CONFIG.json to start from\n"
    "the defaults alone.\n\n"
    "  --out DIR         output directory (created): run.json, energy.csv, particles.pvd,\n"
    "                    particles/*.vtp, frames/*.png, energy.png, shape.png, movie.mp4,\n"
    "                    checkpoint.bin\n"
    "  --set k.p=value   override one key, e.g. --set time.steps=2000 --set kernel.adke.k=0.6\n"
    "                    (value parsed as JSON when it parses, else as a string)\n"
    "  --threads N       OpenMP threads (default: all cores)\n"
    "  --resume          continue from DIR/checkpoint.bin if it exists\n"
    "  --quiet           no progress display\n\n"
    "Exit status: 0 completed, 1 numerical failure, 2 invalid input, 3 other failure.\n";

struct Args {
  std::string config, out;
  std::vector<std::string> sets;
  int threads = 0;
  bool resume = false, quiet = false;
};

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(std::string(name) + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kRunHelp, stdout);
      return false;
    } else if (arg == "--out" || arg == "-o") {
      a.out = value("--out");
    } else if (arg == "--set") {
      a.sets.push_back(value("--set"));
    } else if (arg == "--threads") {
      const std::string v = value("--threads");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end || n < 1 || n > 1024) throw std::runtime_error("--threads must be 1..1024");
      a.threads = static_cast<int>(n);
    } else if (arg == "--resume") {
      a.resume = true;
    } else if (arg == "--quiet" || arg == "-q") {
      a.quiet = true;
    } else if (!arg.empty() && arg[0] == '-' && arg != "-") {
      throw std::runtime_error("unknown option " + arg);
    } else if (a.config.empty()) {
      a.config = arg;
    } else {
      throw std::runtime_error("unexpected argument " + arg);
    }
  }
  if (a.config.empty()) throw std::runtime_error("missing CONFIG.json (see --help)");
  if (a.out.empty()) throw std::runtime_error("missing --out DIR");
  return true;
}

std::string format_duration(double s) {
  char buf[32];
  if (s < 0 || s > 1e7) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  Args args;
  RunConfig config;
  try {
    if (!parse(argc, argv, args)) return 0;
    config::json doc = args.config == "-" ? config::json::object()
                                          : config::read_json_file(args.config);
    for (const auto& s : args.sets) config::apply_override(doc, s);
    config = RunConfig::from_json(doc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop run: %s\n", e.what());
    return 2;
  }
  RunHooks hooks;
  hooks.threads = args.threads;
  hooks.resume = args.resume;
  std::unique_ptr<FrameSink> sink;
  try {
    if (config.output.frames) sink = render::make_frame_sink(config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop run: frames disabled: %s\n", e.what());
  }
  hooks.frames = sink.get();
  const bool tty = isatty(fileno(stderr));
  double last_print = -1e9;
  if (!args.quiet) {
    hooks.on_progress = [&](const Progress& p) {  // called after every step of every phase
      const bool last = p.phase == RunPhase::Run && p.step == p.total_steps;
      if (p.wall_seconds - last_print < (tty ? 0.25 : 10.0) && !last) return;
      last_print = p.wall_seconds;
      if (p.phase == RunPhase::Deformation) {
        std::fprintf(stderr, "%sdeformation: step %ld of at most %ld%s", tty ? "\r" : "",
                     p.phase_step, p.phase_steps, tty ? "   " : "\n");
        return;
      }
      const double pct = p.total_steps ? 100.0 * p.step / p.total_steps : 100.0;
      const double eta = p.steps_per_second > 0 ? (p.total_steps - p.step) / p.steps_per_second
                                                : -1;
      std::fprintf(stderr, "%sstep %ld/%ld (%5.1f%%) t = %.2f  %.0f steps/s  ETA %s  E_kin %.3e"
                           "  dE/E %.1e%s",
                   tty ? "\r" : "", p.step, p.total_steps, pct, p.time, p.steps_per_second,
                   format_duration(eta).c_str(), p.e_kinetic, p.energy_rel_drift,
                   tty ? "   " : "\n");
    };
  }
  const RunResult r = run_simulation(config, args.out, hooks);
  if (!args.quiet && tty) std::fputc('\n', stderr);
  switch (r.status) {
    case RunStatus::Completed:
      std::printf("sphdrop run: %s -> %s\n", r.message.c_str(), args.out.c_str());
      for (const auto& note : r.notes) std::printf("sphdrop run: %s\n", note.c_str());
      return 0;
    case RunStatus::Stopped:
      std::printf("sphdrop run: %s\n", r.message.c_str());
      return 3;
    case RunStatus::Failed:
      std::fprintf(stderr, "sphdrop run: failed (%s): %s\n", to_string(r.failure_kind),
                   r.message.c_str());
      return r.failure_kind == FailureKind::Numerical ? 1
             : r.failure_kind == FailureKind::Input   ? 2
                                                      : 3;
  }
  return 3;
}

int cmd_schema(int argc, char** argv) {
  const bool markdown = argc > 1 && std::strcmp(argv[1], "--markdown") == 0;
  if (argc > 1 && !markdown) {
    std::fputs("usage: sphdrop schema [--markdown]\n  prints the run-configuration JSON Schema "
               "(or the Markdown reference table)\n",
               std::strcmp(argv[1], "--help") == 0 ? stdout : stderr);
    return std::strcmp(argv[1], "--help") == 0 ? 0 : 2;
  }
  if (markdown)
    std::fputs(config::markdown_reference().c_str(), stdout);
  else
    std::printf("%s\n", config::json_schema().dump(2).c_str());
  return 0;
}

}  // namespace sphdrop::cli
