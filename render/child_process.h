// Starting an external program (ffmpeg, ffprobe) the safe way: a fixed argument vector given to
// posix_spawn (no shell, so no quoting or injection), stdin from /dev/null, stdout and stderr
// into files, no other inherited descriptor, an optional working directory, and a wall-clock
// limit after which it is killed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::render {

/// The path of the executable `name`: `name` itself when it contains a '/', else the first
/// executable regular file `name` in the directories of $PATH. Empty when there is none.
std::string find_program(const std::string& name);

struct ChildRequest {
  std::vector<std::string> argv;           // argv[0] is the program's path
  std::filesystem::path working_dir;       // empty: the caller's
  std::filesystem::path stdout_file;       // empty: /dev/null
  std::filesystem::path stderr_file;       // empty: /dev/null
  double timeout_seconds = 60.0;           // > 0; killed (SIGKILL) when exceeded
};

struct ChildResult {
  bool started = false;    // false: posix_spawn failed (see error)
  bool timed_out = false;  // killed after timeout_seconds
  int exit_status = -1;    // exit code when it exited normally, else -1
  int signal = 0;          // the signal that ended it, if any
  double seconds = 0;      // wall time
  std::string error;       // why it could not be started or waited for
  bool succeeded() const { return started && !timed_out && exit_status == 0; }
  /// "exited with status 1", "was killed by signal 9", "ran over 2 s and was stopped", ...
  std::string describe(double timeout_seconds) const;
};

/// Runs the program to its end (or the time limit). Never throws for the program's failures.
ChildResult run_child(const ChildRequest& request);

/// The last `max_lines` non-empty lines of a text file (for error messages), joined by " | ".
std::string tail_of_file(const std::filesystem::path& file, int max_lines = 3);

}  // namespace sphdrop::render
