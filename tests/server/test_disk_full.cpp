// A full disk (issue 9, #7): `sphdrop serve` with its data directory on a 24 MiB tmpfs. A job
// that fills it ends failed (kind resource) and that is recorded although the disk is full
// (the disk reserve makes room for the store), it stays failed after a restart instead of
// running again, and submissions get 507 until space comes back. Needs root to mount the
// tmpfs (CI runs as root); elsewhere it says why and passes without checking anything.
#include "server_process.h"

#include <catch2/catch.hpp>

#include <sys/mount.h>

#include <cerrno>
#include <cstring>

#include <fstream>
#include <sstream>

using namespace sphdrop;
using namespace sphdrop::testing;
namespace fs = std::filesystem;

namespace {

/// A tmpfs of `mib` MiB mounted on a fresh folder, unmounted at the end.
class SmallDisk {
 public:
  explicit SmallDisk(int mib) : dir_("tmpfs") {
    mount_ = dir_.path() / "disk";
    fs::create_directories(mount_);
    const std::string opts = "size=" + std::to_string(mib) + "m";
    if (::geteuid() != 0) {
      why_not_ = "not root";
    } else if (::mount("tmpfs", mount_.c_str(), "tmpfs", 0, opts.c_str()) != 0) {
      why_not_ = std::string("mount failed: ") + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(mount_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why_not() const { return why_not_; }
  const fs::path& path() const { return mount_; }
  const fs::path& outside() const { return dir_.path(); }

 private:
  TempDir dir_;
  fs::path mount_;
  bool mounted_ = false;
  std::string why_not_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("a full disk fails the job as resource (recorded) and submissions get 507", "[restart][disk]") {
  SmallDisk disk(24);
  if (!disk.mounted()) {
    WARN("skipped: a tmpfs is needed for this test (" << disk.why_not() << ")");
    return;
  }
  const fs::path data = disk.path() / "data", log = disk.outside() / "serve.log";
  const std::vector<std::string> options = {"--disk-reserve-bytes", "4194304", "--min-free-bytes",
                                            "8388608", "--max-job-bytes", "1099511627776"};
  // a snapshot of 900 particles (~330 kB) every step fills 24 MiB within a second of running
  const json filler = {{"initial", {{"lattice", {30, 30}}}},
                       {"time", {{"steps", 100000}}},
                       {"output", {{"snapshot_every", 1}, {"frames", false}, {"checkpoint_every", 0}}}};
  std::string id;
  {
    ServerProcess server(data, log, options);
    auto c = server.client();
    REQUIRE(fs::exists(data / ".disk-reserve"));
    id = submit(c, filler);
    const json end = wait_status(c, id, {"failed", "successful", "dismissed"}, 120);
    INFO(slurp(log));
    REQUIRE(end["status"] == "failed");
    CHECK(end["failure"]["kind"] == "resource");
    const std::string reason = end["failure"]["reason"];
    CAPTURE(reason);
    CHECK(reason.find("the disk is full") != std::string::npos);
    CHECK(reason.find(data.string()) == std::string::npos);
    // The end is recorded either way: the failed write removes its partial file (core/io/
    // atomic_file), which can free enough for the store; otherwise the worker releases the reserve.
    if (slurp(log).find("released the disk reserve") == std::string::npos)
      CHECK(slurp(log).find("failed kind=resource") != std::string::npos);

    auto r = c.Post("/processes/sph-drop/execution", submit_body({{"time", {{"steps", 10}}}}), "application/json");
    REQUIRE(r);
    CHECK(r->status == 507);
    CHECK(r->has_header("Retry-After"));
    CHECK(json::parse(r->body)["detail"].get<std::string>().find("min_free_bytes") != std::string::npos);
    CHECK(healthy_within_1s(c));
    server.kill9();
  }
  // recorded for good: after a restart the job is still failed, not running again
  ServerProcess again(data, log, options);
  auto c = again.client();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const json after = json::parse(c.Get(("/jobs/" + id).c_str())->body);
  CHECK(after["status"] == "failed");
  CHECK(after["attempts"] == 1);
  // space comes back (the job's files removed): submissions are taken again and run
  fs::remove_all(data / "jobs" / id);
  const std::string small = submit(c, {{"initial", {{"lattice", {6, 6}}}}, {"time", {{"steps", 20}}}});
  CHECK(wait_status(c, small, {"successful", "failed"}, 60)["status"] == "successful");
  CHECK(eventually([&] { return fs::exists(data / ".disk-reserve"); }, 10));
  CHECK(healthy_within_1s(c));
  CHECK(again.terminate(10) == 0);
}
