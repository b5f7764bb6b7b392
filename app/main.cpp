// sphdrop: SPH simulations of van der Waals liquid drops, as a command-line tool and a service.
#include "app/commands.h"
#include "core/run/openmp_waiting.h"

#include <cstdio>
#include <cstring>
#include <string>

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command commands[] = {
    {"run", sphdrop::cli::cmd_run, "run a simulation: sphdrop run CONFIG.json --out DIR"},
    {"sweep", sphdrop::cli::cmd_sweep, "run a parameter study: points in parallel, summary.csv, sheet"},
    {"analyze", sphdrop::cli::cmd_analyze, "measure a finished run: profile, surface tension, D(t)"},
    {"sheet", sphdrop::cli::cmd_sheet, "compose figure sheets from run directories"},
    {"plot", sphdrop::cli::cmd_plot, "draw energy.png and shape.png from a run's energy.csv"},
    {"render", sphdrop::cli::cmd_render, "re-render a run's frames from its snapshots"},
    {"movie", sphdrop::cli::cmd_movie, "encode a run's frames (or re-rendered ones) into an MP4"},
    {"serve", sphdrop::cli::cmd_serve, "start the HTTP job service (OGC API - Processes)"},
    {"worker", sphdrop::cli::cmd_worker, "run jobs from a shared (PostgreSQL) job store, no HTTP"},
    {"schema", sphdrop::cli::cmd_schema, "print the run-configuration JSON Schema or reference"},
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "sphdrop %s - smoothed particle hydrodynamics of van der Waals drops\n"
               "(Sigalotti, Daza & Donoso 2006: ADKE kernels, cohesive pressure, viscosity,\n"
               "heat conduction)\n\nusage: sphdrop COMMAND [options]   (sphdrop COMMAND --help)\n\n"
               "commands:\n",
               SPHDROP_VERSION);
  for (const auto& c : commands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  sphdrop::choose_openmp_waiting(argv);  // before libgomp starts a thread
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("sphdrop %s\n", SPHDROP_VERSION);
    return 0;
  }
  for (const auto& c : commands)
    if (name == c.name) return c.run(argc - 1, argv + 1);
  std::fprintf(stderr, "sphdrop: unknown command '%s' (see sphdrop --help)\n", name.c_str());
  return 2;
}
