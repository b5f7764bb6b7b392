// ArtifactStore: only what the run wrote is an output (manifest, single-link regular files),
// disk usage, removal; the disk reserve.
#include "core/run/output_manifest.h"
#include "jobs/artifacts.h"
#include "jobs/disk_reserve.h"
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace sphdrop;
using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;
namespace fs = std::filesystem;

namespace {

const std::string kId = "0123456789abcdef0123456789abcdef";

struct Folder {
  TempDir dir{"artifacts"};
  SqliteJobStore store{dir.path() / "jobs.db"};
  ArtifactStore artifacts{dir.path() / "jobs"};
  fs::path job = artifacts.job_dir(kId);

  Folder() { fs::create_directories(job / "particles"); }
  void write(const std::string& name, const std::string& text, bool in_manifest = true) {
    std::ofstream(job / name) << text;
    if (in_manifest) OutputManifest(job).add(name);
  }
  ArtifactStore::Lookup lookup(const std::string& name) const {
    fs::path out;
    return artifacts.resolve(kId, name, out);
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : artifacts.list(kId)) out.push_back(e.name);
    return out;
  }
};

using L = ArtifactStore::Lookup;

}  // namespace

TEST_CASE("only files in the job's output manifest are outputs", "[artifacts]") {
  Folder f;
  f.write("energy.csv", "step\n0\n");
  f.write("particles/particles_00000000.vtp", "<VTKFile/>");
  f.write("planted.txt", "not the run's", false);
  CHECK(f.lookup("energy.csv") == L::Found);
  CHECK(f.lookup("particles/particles_00000000.vtp") == L::Found);
  CHECK(f.lookup("planted.txt") == L::NotFound);
  CHECK(f.names() == std::vector<std::string>{"energy.csv", "particles/particles_00000000.vtp"});
  CHECK(f.lookup(OutputManifest::kFileName) == L::InvalidName);  // hidden
}

TEST_CASE("a hard link to the job store inside a job folder is never served", "[artifacts]") {
  Folder f;
  f.write("energy.csv", "step\n0\n");
  REQUIRE(fs::exists(f.dir.path() / "jobs.db"));
  // named like an output the run wrote, and listed in the manifest: still refused
  fs::remove(f.job / "energy.csv");
  fs::create_hard_link(f.dir.path() / "jobs.db", f.job / "energy.csv");
  fs::create_hard_link(f.dir.path() / "jobs.db", f.job / "jobs.db");
  OutputManifest(f.job).add("jobs.db");
  CHECK(f.lookup("energy.csv") == L::NotFound);
  CHECK(f.lookup("jobs.db") == L::NotFound);
  CHECK(f.names().empty());
  // the same without a manifest (a folder from before manifests)
  fs::remove(f.job / OutputManifest::kFileName);
  CHECK(f.lookup("jobs.db") == L::NotFound);
  CHECK(f.names().empty());
  // a symbolic link neither
  fs::create_symlink(f.dir.path() / "jobs.db", f.job / "store.db");
  CHECK(f.lookup("store.db") == L::NotFound);
}

TEST_CASE("disk usage counts every file of the folder and remove deletes it", "[artifacts]") {
  Folder f;
  f.write("energy.csv", std::string(10000, 'x'));
  std::ofstream(f.job / "checkpoint.bin.tmp") << std::string(20000, 'y');
  std::ofstream(f.job / ".job.log") << std::string(5000, 'z');
  const auto used = f.artifacts.disk_usage(kId);
  CHECK(used >= 35000);
  CHECK(used < 35000 + 5 * 8192);  // block rounding
  CHECK(f.artifacts.disk_usage("not-an-id") == 0);
  CHECK(f.artifacts.remove(kId));
  CHECK_FALSE(fs::exists(f.job));
  CHECK_FALSE(f.artifacts.remove("../jobs"));
}

TEST_CASE("the disk reserve takes its space now and gives it back on release", "[artifacts][disk]") {
  TempDir d("reserve");
  const fs::path file = d.path() / ".disk-reserve";
  DiskReserve reserve(file, 4 << 20);
  REQUIRE(reserve.held());
  CHECK(fs::file_size(file) == (4u << 20));
  CHECK(reserve.release());
  CHECK_FALSE(fs::exists(file));
  CHECK_FALSE(reserve.held());
  CHECK_FALSE(reserve.release());  // nothing left to give
  CHECK(reserve.restore());
  CHECK(fs::file_size(file) == (4u << 20));
  DiskReserve none(d.path() / "none", 0);
  CHECK_FALSE(none.held());
  CHECK_FALSE(fs::exists(d.path() / "none"));
  CHECK(free_bytes(d.path() / "not" / "made" / "yet") > 0);
}
