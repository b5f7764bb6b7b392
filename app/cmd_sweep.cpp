// `sphdrop sweep BASE.json --vary key=v1,v2 ... --out DIR [--jobs N]`: argument parsing and the
// progress display; the work is in sweep/ (plan, local runner, summary, sheet).
#include "app/commands.h"

#include "core/config/schema.h"
#include "app/self_analyze.h"
#include "sweep/local_sweep.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::cli {
namespace {

namespace fs = std::filesystem;
using config::json;

constexpr const char* kSweepHelp =
    "usage: sphdrop sweep BASE.json [--vary key=v1,v2,...]... --out DIR [--jobs N]\n"
    "                     [--threads N] [--set key=value]... [--max-points N] [--no-analyze]\n"
    "Runs a parameter study on the local cores. BASE.json is a run configuration (`-` for the\n"
    "defaults) or a sweep document {\"base\": {...}, \"points\": [{key: value, ...}, ...],\n"
    "\"vary\": {key: [values]}} such as examples/fig1-sweep.json; each --vary adds a grid axis\n"
    "(values as JSON, e.g. --vary initial.lattice=[20,20],[30,30]). Every point is an ordinary\n"
    "run into DIR/pNN/ (frames, movie), then `sphdrop analyze`d. At the end DIR/summary.csv\n"
    "(one row per point: varied values, status, final diagnostics, analysis numbers) and\n"
    "DIR/sheet.png (the final drops side by side). A point already done in DIR with the same\n"
    "configuration is reused, so a stopped sweep continues when started again.\n"
    "  --out DIR        output folder (created)\n"
    "  --jobs N         points at a time (default: the number of cores)\n"
    "  --threads N      OpenMP threads per point (default 1)\n"
    "  --set k=v        override a key of the base configuration (repeatable)\n"
    "  --max-points N   refuse larger sweeps (default 1000)\n"
    "  --no-analyze     skip `sphdrop analyze` (its columns stay empty)\n"
    "Exit status: 0 every point successful, 1 some failed, 2 invalid input, 3 other failure.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Args {
  std::string base, out;
  std::vector<std::string> vary, sets;
  int jobs = 0, threads = 1;
  std::size_t max_points = 1000;
  bool analyze = true;
};

long parse_count(const std::string& text, const char* option, long max) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > max)
    throw UsageError(std::string(option) + ": '" + text + "' must be an integer 1.." + std::to_string(max));
  return v;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--out" || arg == "-o") a.out = value();
    else if (arg == "--vary") a.vary.push_back(value());
    else if (arg == "--set") a.sets.push_back(value());
    else if (arg == "--jobs" || arg == "-j") a.jobs = static_cast<int>(parse_count(value(), "--jobs", 256));
    else if (arg == "--threads") a.threads = static_cast<int>(parse_count(value(), "--threads", 1024));
    else if (arg == "--max-points") a.max_points = static_cast<std::size_t>(parse_count(value(), "--max-points", 100000));
    else if (arg == "--no-analyze") a.analyze = false;
    else if (arg.size() > 1 && arg[0] == '-') throw UsageError("unknown option " + arg);
    else if (a.base.empty()) a.base = arg;
    else throw UsageError("unexpected argument " + arg);
  }
  if (a.base.empty()) throw UsageError("missing BASE.json");
  if (a.out.empty()) throw UsageError("missing --out DIR");
  return a;
}

/// The sweep document from BASE.json, --set and --vary.
json sweep_document(const Args& a) {
  json doc = a.base == "-" ? json::object() : config::read_json_file(a.base);
  if (!sweep::is_sweep_document(doc)) doc = json{{"base", doc}};
  if (!doc.contains("base")) doc["base"] = json::object();
  for (const auto& s : a.sets) config::apply_override(doc["base"], s);
  for (const auto& v : a.vary) sweep::add_vary_option(doc, v);
  return doc;
}

std::string progress_line(const std::vector<sweep::PointState>& states) {
  std::size_t done = 0;
  std::string running;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].status == "running")
      running += " " + states[i].name + " " + std::to_string(states[i].percent) + "%";
    else if (states[i].status != "accepted") ++done;
  }
  return "sweep: " + std::to_string(done) + "/" + std::to_string(states.size()) + " done" +
         (running.empty() ? "" : ";" + running);
}

}  // namespace

int cmd_sweep(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return std::fputs(kSweepHelp, stdout), 0;
  Args args;
  json document;
  sweep::SweepPlan plan;
  try {
    args = parse(argc, argv);
    document = sweep_document(args);
    plan = sweep::plan_sweep(document, args.max_points);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sphdrop sweep: %s (see sphdrop sweep --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop sweep: %s\n", e.what());
    return 2;
  }
  const bool tty = isatty(fileno(stderr));
  auto last_print = std::chrono::steady_clock::now();
  sweep::LocalSweepOptions options;
  options.out = args.out;
  options.jobs = args.jobs;
  options.threads_per_point = args.threads;
  if (args.analyze) options.analyze = analyze_with_self;
  options.on_tick = [&](const std::vector<sweep::PointState>& states) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty && now - last_print < std::chrono::seconds(10)) return;
    last_print = now;
    std::fprintf(stderr, tty ? "\r%-78s" : "%s\n", progress_line(states).c_str());
  };
  options.on_point_done = [&](const sweep::SweepPoint& p, const sweep::PointState& s) {
    std::fprintf(stderr, "%ssweep: %s (%s): %s%s%s\n", tty ? "\r" : "", p.name.c_str(), p.label.c_str(),
                 s.status.c_str(), s.message.empty() ? "" : ": ", s.message.c_str());
  };
  std::fprintf(stderr, "sweep: %zu points into %s\n", plan.points.size(), args.out.c_str());
  try {
    const auto r = sweep::run_local_sweep(plan, document, options);
    if (tty) std::fputc('\n', stderr);
    std::printf("sphdrop sweep: %zu points, %d successful, %d failed in %.1f s -> %s%s%s\n",
                plan.points.size(), r.successful, r.failed, r.wall_seconds, r.summary.string().c_str(),
                r.sheet.empty() ? "" : ", ", r.sheet.string().c_str());
    if (!r.sheet_problem.empty()) std::printf("sphdrop sweep: no sheet: %s\n", r.sheet_problem.c_str());
    return r.failed == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop sweep: %s\n", e.what());
    return 3;
  }
}

}  // namespace sphdrop::cli
