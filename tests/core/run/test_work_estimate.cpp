// The cost estimate against what run_simulation really does: the counts of snapshots, frames,
// checkpoints and energy rows equal those of a real run, and the byte estimates bound the
// real files from above without being vacuous.
#include "core/config/run_config.h"
#include "core/deformation.h"
#include "core/run/run_driver.h"
#include "core/run/work_estimate.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

/// Counts frames instead of drawing them.
struct CountingSink : FrameSink {
  long frames = 0;
  void frame(const FrameData&, const fs::path&) override { ++frames; }
  void finish(const fs::path&) override {}
};

long count_files(const fs::path& dir, const std::string& prefix) {
  long n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  return n;
}

long count_lines(const fs::path& file) {
  std::ifstream in(file);
  long n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

}  // namespace

TEST_CASE("the estimate counts the outputs a real run writes, and bounds their bytes", "[run][estimate]") {
  for (const int dimension : {2, 3}) {
    CAPTURE(dimension);
    config::json cfg = {{"dimension", dimension},
                        {"initial", {{"lattice", dimension == 2 ? config::json{10, 10} : config::json{5, 5, 5}},
                                     {"temperature", 0.4}, {"spacing", 1.2}}},
                        {"time", {{"steps", 95}}},
                        {"output", {{"energy_every", 10}, {"snapshot_every", 30}, {"frame_every", 40},
                                    {"checkpoint_every", 20}, {"keep_checkpoints", true}}}};
    const RunConfig run = RunConfig::from_json(cfg);
    const fs::path dir = fs::temp_directory_path() / ("sphdrop-test-estimate-" + std::to_string(dimension));
    fs::remove_all(dir);
    CountingSink sink;
    RunHooks hooks;
    hooks.frames = &sink;
    REQUIRE(run_simulation(run, dir, hooks).status == RunStatus::Completed);

    const WorkEstimate w = estimate_work(run, run.particle_count());
    CHECK(w.total_steps() == 95);
    CHECK(w.snapshots == count_files(dir / "particles", "particles_"));  // 0, 30, 60, 90, 95
    CHECK(w.snapshots == 5);
    CHECK(w.frames == sink.frames);  // 0, 40, 80, 95
    CHECK(w.frames == 4);
    CHECK(w.energy_rows == count_lines(dir / "energy.csv"));  // header, 0, 10, ..., 90, 95
    // checkpoint.bin, its temporary copy, and checkpoint_NNNNNNNN.bin at 20, 40, 60, 80, 95
    CHECK(w.checkpoint_files == 2 + count_files(dir, "checkpoint_"));

    double snapshots = 0;
    for (const auto& e : fs::directory_iterator(dir / "particles")) snapshots += fs::file_size(e.path());
    snapshots += fs::file_size(dir / "particles.pvd");
    double checkpoints = 0;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".bin") checkpoints += fs::file_size(e.path());
    const double energy = fs::file_size(dir / "energy.csv");
    CHECK(w.snapshot_bytes >= snapshots);
    CHECK(w.snapshot_bytes < 3 * snapshots);
    // the temporary copy is only there while checkpoint.bin is replaced
    CHECK(w.checkpoint_bytes >= checkpoints);
    CHECK(w.energy_bytes >= energy);
    CHECK(w.energy_bytes < 2 * energy);
    fs::remove_all(dir);
  }
}

TEST_CASE("deformation steps: none without elongation, increments x relaxation, the impulse bound",
          "[run][estimate]") {
  InitialOptions i;
  i.aspect_ratio = 1.0;
  i.deformation = DeformationMethod::Incremental;
  i.deformation_increments = 10000;
  i.deformation_relax_steps = 100000;
  CHECK(deformation_steps(i) == 0);
  i.aspect_ratio = 3.0;
  CHECK(deformation_steps(i) == 1'000'000'000L);  // the 10^9 steps inside start-up
  i.deformation = DeformationMethod::Impulse;
  CHECK(deformation_steps(i) == kImpulseMaxSteps);
  i.deformation = DeformationMethod::Instant;
  CHECK(deformation_steps(i) == 0);
}

TEST_CASE("render cost: canvas pixels, disc area from the radius, clipped to the canvas", "[run][estimate]") {
  config::json cfg = {{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 0}}},
                      {"output", {{"frame", {{"width", 8192}, {"height", 8192}, {"particle_radius", 20}}}}}};
  const WorkEstimate big = estimate_work(RunConfig::from_json(cfg), 900);
  CHECK(big.frames == 1);
  CHECK(big.frame_pixels == 8192.0 * 8192.0);
  // the view spans the drop (29 x 0.75) plus a disc radius on either side
  const double r_px = 20 * 8192 / (29 * 0.75 + 40);
  CHECK(big.disc_pixels == Approx(M_PI * r_px * r_px));
  CHECK(big.frame_paint_pixels == Approx(8192.0 * 8192.0 + 900 * M_PI * r_px * r_px));
  CHECK(big.render_pixels() > 1e10);  // the 747 s frame: ~150 s at the 1.2e8 pixels/s measured here

  cfg["output"]["frame"] = {{"width", 800}, {"height", 800}, {"view", {-100, 100, -100, 100}}};
  const WorkEstimate small = estimate_work(RunConfig::from_json(cfg), 900);
  const double r_small = std::max(0.5, 0.3 * 800 / 200.0);  // default radius 0.4 x spacing
  CHECK(small.disc_pixels == Approx(M_PI * r_small * r_small));

  cfg["output"]["frame"] = {{"width", 100}, {"height", 100}, {"particle_radius", 1000}};
  const WorkEstimate clipped = estimate_work(RunConfig::from_json(cfg), 900);
  CHECK(clipped.disc_pixels <= 100.0 * 100.0);
}
