// `sphdrop serve` as a child process (tests that need a real process: SIGKILL, SIGTERM, a
// data directory on its own file system). SPHDROP_BIN names the executable.
#pragma once

#include "live_service.h"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#ifndef SPHDROP_BIN
#error "SPHDROP_BIN (path of the sphdrop executable) must be defined"
#endif

namespace sphdrop::testing {

namespace fs = std::filesystem;

/// `sphdrop serve` as a child process on a free port.
class ServerProcess {
 public:
  /// `extra` options are appended to the command line.
  ServerProcess(const fs::path& data, const fs::path& log, const std::vector<std::string>& extra = {})
      : data_(data) {
    const fs::path port_file = data.parent_path() / "port";
    fs::remove(port_file);
    std::vector<std::string> args = {SPHDROP_BIN, "serve", "--data", data.string(), "--port", "0",
                                     "--port-file", port_file.string(), "--workers", "1",
                                     "--threads-per-job", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    REQUIRE(pid_ > 0);
    REQUIRE(eventually([&] { return fs::exists(port_file) || !alive(); }, 20));
    REQUIRE(alive());
    std::ifstream(port_file) >> port_;
    REQUIRE(port_ > 0);
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool alive() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      status_ = st;
      return false;
    }
    return true;
  }
  void kill9() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    pid_ = -1;
  }
  /// SIGTERM; returns the exit code (-1: did not exit within `seconds`, or died by a signal).
  int terminate(double seconds) {
    ::kill(pid_, SIGTERM);
    if (!eventually([&] { return !alive(); }, seconds, 20)) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(5);
    c.set_read_timeout(10);
    return c;
  }

 private:
  fs::path data_;
  pid_t pid_ = -1;
  int status_ = 0;
  int port_ = 0;
};

}  // namespace sphdrop::testing
