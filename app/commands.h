// Subcommands of the `sphdrop` executable; each returns the process exit code.
#pragma once

namespace sphdrop::cli {

int cmd_run(int argc, char** argv);      // cmd_run.cpp
int cmd_schema(int argc, char** argv);   // cmd_run.cpp
int cmd_analyze(int argc, char** argv);  // cmd_analyze.cpp
int cmd_sheet(int argc, char** argv);    // cmd_render.cpp
int cmd_plot(int argc, char** argv);     // cmd_render.cpp
int cmd_render(int argc, char** argv);   // cmd_render.cpp
int cmd_movie(int argc, char** argv);    // cmd_movie.cpp
int cmd_sweep(int argc, char** argv);    // cmd_sweep.cpp
int cmd_serve(int argc, char** argv);    // cmd_serve.cpp
int cmd_worker(int argc, char** argv);   // cmd_worker.cpp

}  // namespace sphdrop::cli
