// Checkpoint/resume reaches a bit-identical state; results do not depend on the thread count.
#include "core/io/checkpoint.h"
#include "core/run/run_driver.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

config::json config_with(int steps, int checkpoint_every, const std::string& integrator) {
  return {{"initial", {{"lattice", {12, 12}}}},
          {"kernel", {{"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}},
          {"time", {{"steps", steps}, {"integrator", integrator}}},
          {"output",
           {{"energy_every", 25}, {"snapshot_every", 0}, {"frame_every", 0},
            {"checkpoint_every", checkpoint_every}}}};
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <class V>
bool same_vec_bits(const V& a, const V& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].data(), b[i].data(), sizeof(a[i])) != 0) return false;
  return true;
}

void require_identical(const Checkpoint<2>& a, const Checkpoint<2>& b) {
  CHECK(a.step == b.step);
  CHECK(same_vec_bits(a.particles.x, b.particles.x));
  CHECK(same_vec_bits(a.particles.v, b.particles.v));
  CHECK(same_bits(a.particles.U, b.particles.U));
}

Checkpoint<2> run_to_end(const config::json& cfg, const fs::path& dir, int threads, bool resume) {
  RunHooks hooks;
  hooks.threads = threads;
  hooks.resume = resume;
  const RunResult r = run_simulation(RunConfig::from_json(cfg), dir, hooks);
  REQUIRE(r.status == RunStatus::Completed);
  return read_checkpoint<2>(dir / "checkpoint.bin");
}

}  // namespace

TEST_CASE("checkpoint round trip is exact and corruption is detected", "[checkpoint]") {
  const fs::path dir = fs::temp_directory_path() / "sphdrop-test-ckpt-roundtrip";
  fs::remove_all(dir);
  const auto c = run_to_end(config_with(20, 0, "kdk"), dir, 0, false);
  write_checkpoint(dir / "copy.bin", c);
  require_identical(c, read_checkpoint<2>(dir / "copy.bin"));
  CHECK(checkpoint_dimension(dir / "copy.bin") == 2);
  CHECK_THROWS_WITH(read_checkpoint<3>(dir / "copy.bin"), Catch::Contains("2-D"));
  {  // flip one byte in the middle
    std::fstream f(dir / "copy.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(400);
    f.put('\x7f');
  }
  CHECK_THROWS_WITH(read_checkpoint<2>(dir / "copy.bin"), Catch::Contains("checksum"));
}

TEST_CASE("a resumed run is bit-identical to the uninterrupted one", "[checkpoint]") {
  for (const std::string integrator : {"kdk", "midpoint"}) {
    CAPTURE(integrator);
    const fs::path whole = fs::temp_directory_path() / "sphdrop-test-resume-whole";
    const fs::path split = fs::temp_directory_path() / "sphdrop-test-resume-split";
    fs::remove_all(whole);
    fs::remove_all(split);
    const auto uninterrupted = run_to_end(config_with(300, 100, integrator), whole, 0, false);
    // first leg stops at step 170 (checkpoint at the end of the leg), second leg resumes
    run_to_end(config_with(170, 100, integrator), split, 0, false);
    const auto resumed = run_to_end(config_with(300, 100, integrator), split, 0, true);
    require_identical(uninterrupted, resumed);
  }
}

TEST_CASE("two runs with the same thread count are bit-identical", "[checkpoint][threads]") {
  // pair sums are reduced per thread in a fixed order: repeatable for a given thread count
  // (different thread counts agree to round-off only)
  for (int threads : {1, 2}) {
    const fs::path one = fs::temp_directory_path() / "sphdrop-test-repeat-1";
    const fs::path two = fs::temp_directory_path() / "sphdrop-test-repeat-2";
    fs::remove_all(one);
    fs::remove_all(two);
    require_identical(run_to_end(config_with(150, 0, "kdk"), one, threads, false),
                      run_to_end(config_with(150, 0, "kdk"), two, threads, false));
  }
}
