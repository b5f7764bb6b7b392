// Checkpoint/resume reaches a bit-identical state; results do not depend on the thread count.
#include "core/io/checkpoint.h"
#include "core/run/run_driver.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

config::json config_with(int steps, int checkpoint_every, const std::string& integrator,
                         int side = 12) {
  return {{"initial", {{"lattice", {side, side}}}},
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

TEST_CASE("a checkpoint streamed from the state in place is the run's file byte for byte",
          "[checkpoint]") {
  const fs::path dir = fs::temp_directory_path() / "sphdrop-test-ckpt-view";
  fs::remove_all(dir);
  const auto c = run_to_end(config_with(20, 0, "kdk"), dir, 0, false);
  // the run driver writes through a CheckpointView of its Simulation; the copy written from
  // the Checkpoint it was read back into must be the same bytes
  write_checkpoint(dir / "copy.bin", c);
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  CHECK(bytes(dir / "copy.bin") == bytes(dir / "checkpoint.bin"));
  const CheckpointView<2> view{c.particles, c.step + 1, c.time, c.initial_energy, c.config_json};
  write_checkpoint(dir / "view.bin", view);
  const auto back = read_checkpoint<2>(dir / "view.bin");
  CHECK(back.step == c.step + 1);
  require_identical(Checkpoint<2>{c.particles, c.step + 1, c.time, c.initial_energy, ""}, back);
  CHECK(back.config_json == c.config_json);
  // a directory that cannot take the file: the error names it, and no temporary is left
  CHECK_THROWS_WITH(write_checkpoint(dir / "missing" / "c.bin", view), Catch::Contains("checkpoint"));
  CHECK_FALSE(fs::exists(dir / "missing"));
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

TEST_CASE("a resumed run is bit-identical to the uninterrupted one on 2 threads as well",
          "[checkpoint][threads]") {
  // On several threads the pair sums depend on the threads' shares of the list, which are
  // balanced at each rebuild; a run rebuilds its list wherever it writes a checkpoint, as the
  // resumed run does when it starts. A 40 x 40 lattice is big enough for the shares to move
  // (without the rebuild all 1600 particles differ at step 1200).
  for (const std::string integrator : {"kdk", "midpoint"}) {
    CAPTURE(integrator);
    const fs::path whole = fs::temp_directory_path() / "sphdrop-test-resume2-whole";
    const fs::path split = fs::temp_directory_path() / "sphdrop-test-resume2-split";
    fs::remove_all(whole);
    fs::remove_all(split);
    const auto uninterrupted = run_to_end(config_with(1200, 300, integrator, 40), whole, 2, false);
    run_to_end(config_with(400, 300, integrator, 40), split, 2, false);  // checkpoints 300, 400
    const auto resumed = run_to_end(config_with(1200, 300, integrator, 40), split, 2, true);
    require_identical(uninterrupted, resumed);
    fs::remove_all(whole);
    fs::remove_all(split);
  }
}

TEST_CASE("a version-1 checkpoint (without h) is still read", "[checkpoint]") {
  const fs::path dir = fs::temp_directory_path() / "sphdrop-test-ckpt-v1";
  fs::remove_all(dir);
  const auto c = run_to_end(config_with(20, 0, "kdk"), dir, 0, false);
  std::string bytes;
  {
    std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // version 2 is version 1 with N h before the checksum: drop them, set the version, re-sum
  auto with_version = [](std::string body, std::uint32_t version) {
    std::memcpy(&body[12], &version, 4);  // after the 12-byte magic
    std::uint64_t hash = 1469598103934665603ull;  // FNV-1a, 64-bit
    for (unsigned char ch : body) hash = (hash ^ ch) * 1099511628211ull;
    return body.append(reinterpret_cast<const char*>(&hash), 8);
  };
  auto write = [&](const fs::path& path, const std::string& data) {
    std::ofstream out(path, std::ios::binary);
    out << data;
  };
  const std::size_t n = c.particles.size();
  write(dir / "v1.bin", with_version(bytes.substr(0, bytes.size() - 8 - 8 * n), 1));
  const Checkpoint<2> old = read_checkpoint<2>(dir / "v1.bin");
  require_identical(c, old);
  CHECK(std::all_of(old.particles.h.begin(), old.particles.h.end(), [](double h) { return h == 0.0; }));
  CHECK(std::all_of(c.particles.h.begin(), c.particles.h.end(), [](double h) { return h > 0.0; }));
  write(dir / "v3.bin", with_version(bytes.substr(0, bytes.size() - 8), 3));
  CHECK_THROWS_WITH(read_checkpoint<2>(dir / "v3.bin"), Catch::Contains("unsupported version 3"));
  fs::remove_all(dir);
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
