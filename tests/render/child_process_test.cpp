// External programs started without a shell: arguments arrive literally, output lands in the
// named files, failures and time limits are reported, never thrown.
#include "render/child_process.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {
std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("find_program looks in PATH and checks paths given with a slash", "[child]") {
  CHECK(render::find_program("sh").find("/sh") != std::string::npos);
  CHECK(render::find_program("/bin/sh") == "/bin/sh");
  CHECK(render::find_program("sphdrop-no-such-program").empty());
  CHECK(render::find_program("/nonexistent/ffmpeg").empty());
  const auto dir = test::scratch_dir("child_find");
  std::ofstream(dir / "plain") << "#!/bin/sh\n";
  fs::permissions(dir / "plain", fs::perms::owner_read | fs::perms::owner_write);
  CHECK(render::find_program((dir / "plain").string()).empty());  // a file, not executable
  CHECK(render::find_program(dir.string()).empty());                // a directory
  CHECK(render::find_program("").empty());
}

TEST_CASE("arguments reach the program literally: no shell expands them", "[child]") {
  const auto dir = test::scratch_dir("child_literal");
  render::ChildRequest r;
  const std::string hostile = "$(touch pwned); `touch pwned2` * ; rm -rf x && echo 'q\"";
  r.argv = {render::find_program("echo"), hostile};
  r.working_dir = dir;
  r.stdout_file = dir / "out.txt";
  const auto result = render::run_child(r);
  REQUIRE(result.succeeded());
  CHECK(read_text(dir / "out.txt") == hostile + "\n");
  CHECK_FALSE(fs::exists(dir / "pwned"));
  CHECK_FALSE(fs::exists(dir / "pwned2"));
}

TEST_CASE("the working directory and stderr file are the child's", "[child]") {
  const auto dir = test::scratch_dir("child_cwd");
  render::ChildRequest r;
  r.argv = {"/bin/sh", "-c", "pwd; echo oops >&2; exit 3"};
  r.working_dir = dir;
  r.stdout_file = dir / "out.txt";
  r.stderr_file = dir / "err.txt";
  const auto result = render::run_child(r);
  CHECK(result.started);
  CHECK(result.exit_status == 3);
  CHECK_FALSE(result.succeeded());
  CHECK(result.describe(r.timeout_seconds) == "exited with status 3");
  CHECK(fs::equivalent(read_text(dir / "out.txt").substr(0, read_text(dir / "out.txt").size() - 1), dir));
  CHECK(render::tail_of_file(dir / "err.txt") == "oops");
}

TEST_CASE("a program that cannot start or overruns its time is reported", "[child]") {
  render::ChildRequest missing;
  missing.argv = {"/nonexistent/program"};
  const auto m = render::run_child(missing);
  CHECK_FALSE(m.started);
  CHECK(m.describe(1).find("could not be started") == 0);

  render::ChildRequest slow;
  slow.argv = {"/bin/sleep", "30"};
  slow.timeout_seconds = 0.3;
  const auto s = render::run_child(slow);
  CHECK(s.timed_out);
  CHECK(s.seconds < 5.0);
  CHECK(s.describe(0.3) == "ran over 0.3 s and was stopped");
}

TEST_CASE("tail_of_file keeps the last non-empty lines", "[child]") {
  const auto dir = test::scratch_dir("child_tail");
  std::ofstream(dir / "log.txt") << "one\n\ntwo\nthree\n  \nfour\n";
  CHECK(render::tail_of_file(dir / "log.txt", 2) == "three | four");
  CHECK(render::tail_of_file(dir / "missing.txt").empty());
}

TEST_CASE("the child inherits none of our other descriptors", "[child]") {
  const auto dir = test::scratch_dir("child_fds");
  const int fd = ::open((dir / "held.txt").c_str(), O_WRONLY | O_CREAT, 0644);  // no O_CLOEXEC
  REQUIRE(fd >= 0);
  REQUIRE(::dup2(fd, 57) == 57);
  render::ChildRequest r;
  r.argv = {"/bin/sh", "-c", "if [ -e /proc/$$/fd/57 ]; then echo inherited; else echo closed; fi"};
  r.stdout_file = dir / "out.txt";
  REQUIRE(render::run_child(r).succeeded());
  ::close(57);
  ::close(fd);
  std::ifstream in(dir / "out.txt");
  std::string said;
  std::getline(in, said);
  CHECK(said == "closed");
}
