#include "render/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace sphdrop::render {
namespace {

using Clock = std::chrono::steady_clock;

bool is_executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

/// posix_spawn's file actions, released with the object.
class FileActions {
 public:
  FileActions() { ok_ = posix_spawn_file_actions_init(&actions_) == 0; }
  ~FileActions() {
    if (ok_) posix_spawn_file_actions_destroy(&actions_);
  }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;

  void open(int fd, const std::filesystem::path& file, int flags) {
    const std::string path = file.empty() ? "/dev/null" : file.string();
    paths_.push_back(path);
    if (ok_) ok_ = posix_spawn_file_actions_addopen(&actions_, fd, paths_.back().c_str(), flags, 0644) == 0;
  }
  /// The child gets no other descriptor of ours (the server's sockets, database, files).
  void close_the_rest() {
    if (ok_) ok_ = posix_spawn_file_actions_addclosefrom_np(&actions_, 3) == 0;
  }
  void chdir(const std::filesystem::path& dir) {
    if (dir.empty()) return;
    paths_.push_back(dir.string());
    if (ok_) ok_ = posix_spawn_file_actions_addchdir_np(&actions_, paths_.back().c_str()) == 0;
  }
  bool ok() const { return ok_; }
  const posix_spawn_file_actions_t* get() const { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_{};
  std::vector<std::string> paths_;  // kept alive until spawn (the actions hold pointers)
  bool ok_ = false;
};

}  // namespace

std::string find_program(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return is_executable_file(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    if (is_executable_file(candidate)) return candidate;
  }
  return "";
}

std::string ChildResult::describe(double timeout_seconds) const {
  std::ostringstream os;
  if (!started) os << "could not be started (" << error << ")";
  else if (timed_out) os << "ran over " << timeout_seconds << " s and was stopped";
  else if (signal != 0) os << "was killed by signal " << signal;
  else if (exit_status != 0) os << "exited with status " << exit_status;
  else os << "succeeded";
  return os.str();
}

ChildResult run_child(const ChildRequest& request) {
  ChildResult result;
  if (request.argv.empty()) {
    result.error = "no program given";
    return result;
  }
  FileActions actions;
  actions.open(STDIN_FILENO, "", O_RDONLY);
  actions.open(STDOUT_FILENO, request.stdout_file, O_WRONLY | O_CREAT | O_TRUNC);
  actions.open(STDERR_FILENO, request.stderr_file, O_WRONLY | O_CREAT | O_TRUNC);
  actions.close_the_rest();
  actions.chdir(request.working_dir);
  if (!actions.ok()) {
    result.error = "posix_spawn file actions failed";
    return result;
  }
  std::vector<char*> argv;
  for (const auto& a : request.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  const auto t0 = Clock::now();
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], actions.get(), nullptr, argv.data(), environ);
  if (rc != 0) {
    result.error = std::strerror(rc);
    return result;
  }
  result.started = true;
  const auto deadline = t0 + std::chrono::duration<double>(request.timeout_seconds);
  int status = 0;
  for (auto pause = std::chrono::milliseconds(1);;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      result.error = std::string("waitpid: ") + std::strerror(errno);
      result.exit_status = -1;
      result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      return result;
    }
    if (Clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      result.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (WIFEXITED(status)) result.exit_status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

std::string tail_of_file(const std::filesystem::path& file, int max_lines) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    lines.push_back(line.substr(0, 300));
    if (static_cast<int>(lines.size()) > max_lines) lines.erase(lines.begin());
  }
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : " | ") + l;
  return out;
}

}  // namespace sphdrop::render
