#include "core/run/run_driver.h"

#include "core/deformation.h"
#include "core/diagnostics.h"
#include "core/io/atomic_file.h"
#include "core/io/checkpoint.h"
#include "core/io/energy_log.h"
#include "core/io/fields.h"
#include "core/io/vtp.h"
#include "core/run/output_manifest.h"
#include "core/run/work_estimate.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <sys/statvfs.h>

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <new>

namespace sphdrop {

const char* to_string(FailureKind kind) {
  switch (kind) {
    case FailureKind::Input: return "input";
    case FailureKind::Numerical: return "numerical";
    case FailureKind::Resource: return "resource";
    case FailureKind::Timeout: return "timeout";
    case FailureKind::Internal: return "internal";
  }
  return "internal";
}

namespace {

namespace fs = std::filesystem;

/// Every occurrence of `from` in `text` replaced by `to`.
std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size()))
    text.replace(pos, from.size(), to);
  return text;
}

}  // namespace

std::string hide_path(std::string text, const std::filesystem::path& path, const std::string& shown_as) {
  std::error_code ec;
  for (const fs::path& p : {fs::absolute(path, ec), path}) {
    std::string name = p.string();
    while (name.size() > 1 && name.back() == '/') name.pop_back();
    if (name.empty() || name == "." || name == "/") continue;
    text = replace_all(text, name + "/", shown_as.empty() ? "" : shown_as + "/");
    text = replace_all(text, name, shown_as.empty() ? "." : shown_as);
  }
  return text;
}

const char* to_string(RunPhase phase) {
  return phase == RunPhase::Deformation ? "deformation" : "run";
}

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A failure that carries its kind up to run_simulation.
struct RunFailure : std::runtime_error {
  RunFailure(FailureKind k, const std::string& what) : std::runtime_error(what), kind(k) {}
  FailureKind kind;
};

/// should_stop() said yes during the deformation phase: unwinds out of it.
struct StopRequested {};

/// The message with the run's own folder left out of the paths it names (files read
/// "particles/particles_00000100.vtp") and the checkpoint it started from named by its role.
std::string without_paths(std::string message, const fs::path& dir, const fs::path& start_checkpoint) {
  if (!start_checkpoint.empty()) message = hide_path(message, start_checkpoint, "the parent job's checkpoint");
  return hide_path(message, dir, "");
}

/// True when the file system holding `dir` has (almost) no space left for an unprivileged
/// writer, i.e. a failed write was most likely a full disk.
bool disk_full(const fs::path& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return false;
  return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize) < 1024.0 * 1024.0;
}

template <int D>
FrameData make_frame(const Simulation<D>& sim) {
  const auto& p = sim.particles();
  const std::size_t n = p.size();
  FrameData f;
  f.step = sim.step_count();
  f.time = sim.time();
  f.dimension = D;
  f.x.resize(n);
  f.y.resize(n);
  if (D == 3) f.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.x[i] = p.x[i][0];
    f.y[i] = p.x[i][1];
    if constexpr (D == 3) f.z[i] = p.x[i][2];
  }
  for (const io::ParticleField& field : io::particle_fields()) {
    if (field.colour) f.fields[field.name] = io::field_values(field, p);
    if (field.components == 3) f.vectors[field.name] = io::field_values(field, p);
  }
  return f;
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path, text);  // errors become Resource failures in writing()
}

template <int D>
class Runner {
 public:
  Runner(const RunConfig& config, fs::path out, const RunHooks& hooks)
      : cfg_(config), out_(std::move(out)), hooks_(hooks) {
    progress_.phase_steps = deformation_steps(cfg_.initial);
    progress_.work_total = progress_.phase_steps + cfg_.steps;
    progress_.total_steps = cfg_.steps;
    progress_.t_end = cfg_.steps * cfg_.physics.dt;
  }

  RunResult run() {
    start_ = Clock::now();
    writing("particles/", [&] { fs::create_directories(out_ / "particles"); });
    writing(OutputManifest::kFileName, [&] { manifest_ = std::make_unique<OutputManifest>(out_); });
    const fs::path ckpt = out_ / "checkpoint.bin";
    const bool resuming = hooks_.resume && fs::exists(ckpt);
    RunResult result;
    if (resuming) {
      resume_from(ckpt);
    } else {
      try {
        start_fresh();
      } catch (const StopRequested&) {  // nothing worth keeping: the next attempt starts afresh
        result.status = RunStatus::Stopped;
        result.message = "stopped in the deformation phase at step " +
                         std::to_string(progress_.phase_step) + " of " +
                         std::to_string(progress_.phase_steps);
        result.wall_seconds = seconds();
        write_run_json("stopped", &result);
        return result;
      }
    }
    first_step_ = sim_->step_count();
    enter_run_phase();
    write_run_json("running", nullptr);
    writing("energy.csv", [&] {
      log_ = std::make_unique<io::EnergyLog>(out_ / "energy.csv", resuming ? sim_->step_count() : -1);
    });
    record("energy.csv");
    if (!resuming) {
      record_diagnostics();
      write_snapshot();
      write_frame();
    }
    try {
      while (sim_->step_count() < cfg_.steps) {
        if (hooks_.should_stop && hooks_.should_stop()) {
          write_checkpoint_now(AfterCheckpoint::stop);
          result.status = RunStatus::Stopped;
          result.message = "stopped at step " + std::to_string(sim_->step_count());
          break;
        }
        sim_->step();
        after_step();
      }
    } catch (const NumericalFailure& e) {
      write_snapshot();  // the state that failed, for inspection
      throw RunFailure(FailureKind::Numerical, e.what());
    }
    if (result.status == RunStatus::Completed) result.notes = finish_outputs();
    result.steps_done = sim_->step_count();
    result.time = sim_->time();
    result.wall_seconds = seconds();
    if (result.status == RunStatus::Completed) {
      const Diagnostics d = measure(*sim_);
      const double rate = (sim_->step_count() - first_step_) * double(sim_->particles().size()) /
                          std::max(result.wall_seconds, 1e-9);
      char line[512];
      std::snprintf(line, sizeof line,
                    "completed %ld steps (t = %.3f) of %zu particles in %.1f s (%.3g "
                    "particle-steps/s); E drift %.2e, a/b %.3f, R %.3f, T %.4f",
                    result.steps_done, result.time, sim_->particles().size(),
                    result.wall_seconds, rate, relative_drift(d), d.aspect_ratio, d.radius,
                    d.t_mean);
      result.message = line;
      if (d.liquid_fraction < 0.999) {  // vapour or strays: the drop's own shape too
        std::snprintf(line, sizeof line, "; liquid (%.1f %% of the particles) a/b %.3f, R %.3f",
                      100.0 * d.liquid_fraction, d.aspect_ratio_liquid, d.radius_liquid);
        result.message += line;
      }
      write_run_json("successful", &result);
    } else {
      write_run_json("stopped", &result);
    }
    return result;
  }

 private:
  double seconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

  double relative_drift(const Diagnostics& d) const {
    return std::fabs(d.e_total - e0_) / std::max(std::fabs(e0_), 1e-300);
  }

  /// Runs `write`, which writes the output `name`; any failure of it becomes a resource failure
  /// naming the output (and the full disk, when that is why).
  template <class Write>
  void writing(const std::string& name, Write&& write) {
    try {
      write();
    } catch (const RunFailure&) {
      throw;
    } catch (const std::exception& e) {
      const std::string why = disk_full(out_) ? "the disk is full" : e.what();
      throw RunFailure(FailureKind::Resource, name + " cannot be written: " + why);
    }
  }

  /// Lists `name` in the output manifest.
  void record(const std::string& name) {
    writing(OutputManifest::kFileName, [&] { manifest_->add(name); });
  }

  void start_fresh() {
    const bool chained = !hooks_.start_checkpoint.empty();
    if (cfg_.initial.from_job && !chained)
      throw RunFailure(FailureKind::Input, "initial.from_job names a job of the service; runs outside "
                                           "it start from initial.from_checkpoint");
    if (chained || cfg_.initial.from_checkpoint) {
      const fs::path src = chained ? hooks_.start_checkpoint : fs::path(*cfg_.initial.from_checkpoint);
      const char* key = chained ? "initial.from_job" : "initial.from_checkpoint";
      Checkpoint<D> c;
      try {
        c = read_checkpoint<D>(src);
      } catch (const std::exception& e) {
        throw RunFailure(FailureKind::Input, std::string(key) + ": " + e.what());
      }
      Particles<D> p = std::move(c.particles);
      sim_ = std::make_unique<Simulation<D>>(cfg_.physics, std::move(p));
      sim_->refresh();
    } else {
      sim_ = std::make_unique<Simulation<D>>(cfg_.physics, make_lattice<D>(cfg_.initial));
      sim_->set_uniform_temperature(cfg_.initial.temperature);
    }
    progress_.particles = static_cast<long>(sim_->particles().size());
    if (cfg_.initial.aspect_ratio > 1.0) deform();
    sim_->set_clock(0.0, 0);
    e0_ = measure(*sim_).e_total;
  }

  /// Eq. 16 about the centre of mass, v = 0, each particle keeps its temperature (C15).
  void deform() {
    progress_.phase = RunPhase::Deformation;
    if (cfg_.initial.deformation == DeformationMethod::Impulse) {
      deformation_ = release_by_impulse(*sim_, cfg_.initial.aspect_ratio, 0.005,
                                        [this] { deformation_step_done(); })
                         .to_json();
      return;
    }
    const double s_total = elongation_factor(cfg_.initial.aspect_ratio);
    const bool incremental = cfg_.initial.deformation == DeformationMethod::Incremental;
    const int increments = incremental ? cfg_.initial.deformation_increments : 1;
    const double s_step = std::pow(s_total, 1.0 / increments);
    for (int k = 0; k < increments; ++k) {
      const std::vector<double> T = sim_->particles().T;
      move_to_rest_frame(sim_->mutable_particles());
      stretch(sim_->mutable_particles(), s_step);
      sim_->set_temperatures(T);
      if (!incremental) break;
      for (int i = 0; i < cfg_.initial.deformation_relax_steps; ++i) {
        sim_->step();
        deformation_step_done();
      }
    }
    if (incremental) {
      const std::vector<double> T = sim_->particles().T;
      move_to_rest_frame(sim_->mutable_particles());
      sim_->set_temperatures(T);
    }
    deformation_ = {{"method", incremental ? "incremental" : "instant"},
                    {"aspect_ratio_reached", measure(*sim_).aspect_ratio}};
  }

  /// One time step of the deformation phase is done: progress, then the stop check.
  void deformation_step_done() {
    ++progress_.phase_step;
    ++progress_.work_done;
    ++steps_here_;
    report_progress();
    if (hooks_.should_stop && hooks_.should_stop()) throw StopRequested{};
  }

  /// The deformation (whatever it took, at most its bound) is over; the run phase begins.
  void enter_run_phase() {
    const long deformation_bound = progress_.work_total - cfg_.steps;
    progress_.phase = RunPhase::Run;
    progress_.phase_steps = cfg_.steps;
    progress_.phase_step = sim_->step_count();
    progress_.step = sim_->step_count();
    progress_.time = sim_->time();
    progress_.work_done = deformation_bound + sim_->step_count();
    progress_.particles = static_cast<long>(sim_->particles().size());
  }

  void report_progress() {
    if (!hooks_.on_progress) return;
    progress_.wall_seconds = seconds();
    progress_.steps_per_second = progress_.wall_seconds > 0 ? steps_here_ / progress_.wall_seconds : 0;
    hooks_.on_progress(progress_);
  }

  void resume_from(const fs::path& ckpt) {
    Checkpoint<D> c = read_checkpoint<D>(ckpt);
    e0_ = c.initial_energy;
    sim_ = std::make_unique<Simulation<D>>(cfg_.physics, std::move(c.particles), c.time, c.step);
    // densities and T for diagnostics; the stored rates are kept (refresh recomputes them
    // from v and U, and only the stored ones continue the run bit-identically)
    const auto acc = sim_->particles().acc;
    const auto dUdt = sim_->particles().dUdt;
    sim_->refresh();
    if (cfg_.physics.integrator == Integrator::KickDriftKick) {
      sim_->mutable_particles().acc = acc;
      sim_->mutable_particles().dUdt = dUdt;
    }
    if (fs::exists(out_ / "particles.pvd")) {
      for (const auto& e : io::read_pvd(out_ / "particles.pvd"))
        if (e.time <= c.time + 1e-12) pvd_.push_back(e);
    }
  }

  void after_step() {
    const long s = sim_->step_count();
    const bool last = s == cfg_.steps;
    const auto& o = cfg_.output;
    progress_.step = progress_.phase_step = s;
    progress_.time = sim_->time();
    ++progress_.work_done;
    ++steps_here_;
    if (s % o.energy_every == 0 || last) record_diagnostics();
    else report_progress();
    if ((o.snapshot_every > 0 && s % o.snapshot_every == 0) || last) write_snapshot();
    if ((o.frame_every > 0 && s % o.frame_every == 0) || last) write_frame();
    if ((o.checkpoint_every > 0 && s % o.checkpoint_every == 0) || last)
      write_checkpoint_now(last ? AfterCheckpoint::stop : AfterCheckpoint::go_on);
  }

  void record_diagnostics() {
    const Diagnostics d = measure(*sim_);
    writing("energy.csv", [&] { log_->write(d, seconds()); });
    progress_.step = d.step;
    progress_.time = d.time;
    progress_.e_kinetic = d.e_kinetic;
    progress_.e_thermal = d.e_thermal;
    progress_.e_cohesive = d.e_cohesive;
    progress_.e_total = d.e_total;
    progress_.energies = energies_json(d);
    progress_.energy_rel_drift = relative_drift(d);
    progress_.particles = static_cast<long>(sim_->particles().size());
    report_progress();
    progress_.energies = nullptr;  // only diagnostic steps carry them: other reports stay cheap
  }

  void write_snapshot() {
    const long s = sim_->step_count();
    if (s == last_snapshot_) return;
    last_snapshot_ = s;
    char name[64];
    std::snprintf(name, sizeof name, "particles/particles_%08ld.vtp", s);
    writing(name, [&] { io::write_vtp(out_ / name, sim_->step_count(), sim_->time(), sim_->particles()); });
    record(name);
    pvd_.push_back({sim_->time(), name});
    writing("particles.pvd", [&] { io::write_pvd(out_ / "particles.pvd", pvd_); });
    record("particles.pvd");
  }

  void write_frame() {
    if (!hooks_.frames || !cfg_.output.frames) return;
    const long s = sim_->step_count();
    if (s == last_frame_) return;
    last_frame_ = s;
    drawing([&] { hooks_.frames->frame(make_frame(*sim_), out_); });
  }

  /// Runs a call into the frame sink and records what it wrote. A failure is a resource
  /// failure when the disk is full and keeps its own kind otherwise.
  template <class Draw>
  void drawing(Draw&& draw) {
    try {
      draw();
    } catch (const std::exception& e) {
      if (disk_full(out_)) throw RunFailure(FailureKind::Resource, "frames cannot be written: the disk is full");
      throw;
    }
    for (const auto& name : hooks_.frames->take_written()) record(name);
  }

  /// Whether the run takes more steps after a checkpoint.
  enum class AfterCheckpoint { go_on, stop };

  void write_checkpoint_now(AfterCheckpoint after) {
    const std::string config_json = cfg_.normalised.dump();
    const CheckpointView<D> c{sim_->particles(), sim_->step_count(), sim_->time(), e0_, config_json};
    writing("checkpoint.bin", [&] { write_checkpoint(out_ / "checkpoint.bin", c); });
    record("checkpoint.bin");
    // the steps that follow use the list a run resumed from this checkpoint starts with; after
    // the last step none follow (the pair virial of the final analysis takes the same pairs in
    // the same order from either list), and a build of 10^6 particles takes seconds
    if (after == AfterCheckpoint::go_on) sim_->rebuild_neighbor_list();
    if (cfg_.output.keep_checkpoints) {
      char name[64];
      std::snprintf(name, sizeof name, "checkpoint_%08ld.bin", c.step);
      writing(name, [&] {
        fs::copy_file(out_ / "checkpoint.bin", out_ / name, fs::copy_options::overwrite_existing);
      });
      record(name);
    }
  }

  std::vector<std::string> finish_outputs() {
    write_snapshot();
    write_frame();
    if (!hooks_.frames || !cfg_.output.frames) return {};
    drawing([&] { hooks_.frames->finish(out_); });
    return hooks_.frames->notes();
  }

  void write_run_json(const std::string& status, const RunResult* result) {
    config::json j;
    j["program"] = "sphdrop";
    j["version"] = SPHDROP_VERSION;
    j["status"] = status;
    j["config"] = cfg_.normalised;
    j["definitions"] = {
        {"aspect_ratio", "sqrt(lambda_max/lambda_min) of the inertia tensor about the centre of mass"},
        {"deformation", "(I_yy - I_xx)/(I_yy + I_xx)"},
        {"radius", "equivalent radius sqrt(2<r^2>) (2-D), sqrt(5<r^2>/3) (3-D)"},
        {"liquid_fraction",
         "fraction of the particles denser than a quarter of the mean density of those denser than "
         "rho_max/4 (the liquid; the *_liquid values are of these alone)"}};
    for (const EnergyTerm& e : energy_terms()) j["definitions"][e.name] = e.definition;
    if (sim_) {
      const Diagnostics d = measure(*sim_);
      j["summary"] = {{"particles", sim_->particles().size()},
                      {"step", d.step},
                      {"time", d.time},
                      {"e_total_initial", e0_},
                      {"energy_rel_drift", relative_drift(d)},
                      {"aspect_ratio", d.aspect_ratio},
                      {"radius", d.radius},
                      {"liquid_fraction", d.liquid_fraction},
                      {"aspect_ratio_liquid", d.aspect_ratio_liquid},
                      {"deformation_liquid", d.deformation_liquid},
                      {"radius_liquid", d.radius_liquid},
                      {"t_mean", d.t_mean},
                      {"rho_max", d.rho_max},
                      {"h_min", d.h_min},
                      {"h_max", d.h_max},
                      {"neighbor_builds", sim_->neighbor_builds()}};
      j["summary"].update(energies_json(d));
    }
    if (!deformation_.is_null()) j["deformation"] = deformation_;
    if (result) {
      j["summary"]["wall_seconds"] = result->wall_seconds;
      j["summary"]["message"] = result->message;
      if (!result->notes.empty()) j["notes"] = result->notes;
    }
    writing("run.json", [&] { write_text_atomic(out_ / "run.json", j.dump(2) + "\n"); });
    record("run.json");
  }

  const RunConfig& cfg_;
  fs::path out_;
  const RunHooks& hooks_;
  std::unique_ptr<Simulation<D>> sim_;
  std::unique_ptr<io::EnergyLog> log_;
  std::unique_ptr<OutputManifest> manifest_;
  std::vector<io::PvdEntry> pvd_;
  Progress progress_;
  long steps_here_ = 0;  // time steps this process ran, over all phases
  Clock::time_point start_;
  double e0_ = 0.0;
  config::json deformation_;  // how the initial elongation was reached (fresh runs only)
  long last_snapshot_ = -1, last_frame_ = -1;
  long first_step_ = 0;  // where this process's part of the run began (resume point)
};

RunResult failed(FailureKind kind, std::string message) {
  RunResult r;
  r.status = RunStatus::Failed;
  r.failure_kind = kind;
  r.message = std::move(message);
  return r;
}

}  // namespace

RunResult run_simulation(const RunConfig& config, const fs::path& out_dir, const RunHooks& hooks) {
  const int saved_threads = omp_get_max_threads();
  if (hooks.threads > 0) omp_set_num_threads(hooks.threads);
  RunResult result;
  const auto t0 = Clock::now();
  try {
    if (config.physics.dimension == 3)
      result = Runner<3>(config, out_dir, hooks).run();
    else
      result = Runner<2>(config, out_dir, hooks).run();
  } catch (const RunFailure& e) {
    result = failed(e.kind, e.what());
  } catch (const NumericalFailure& e) {
    result = failed(FailureKind::Numerical, e.what());
  } catch (const config::ConfigError& e) {
    result = failed(FailureKind::Input, e.what());
  } catch (const std::bad_alloc&) {
    result = failed(FailureKind::Resource, "out of memory");
  } catch (const fs::filesystem_error& e) {
    result = failed(FailureKind::Resource, e.what());
  } catch (const std::exception& e) {
    result = failed(disk_full(out_dir) ? FailureKind::Resource : FailureKind::Internal, e.what());
  }
  if (result.status == RunStatus::Failed) {
    result.message = without_paths(result.message, out_dir, hooks.start_checkpoint);
    result.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    try {
      config::json j = {{"program", "sphdrop"}, {"version", SPHDROP_VERSION},
                        {"status", "failed"}, {"config", config.normalised},
                        {"failure", {{"kind", to_string(result.failure_kind)},
                                     {"reason", result.message}}}};
      fs::create_directories(out_dir);
      write_text_atomic(out_dir / "run.json", j.dump(2) + "\n");
      OutputManifest(out_dir).add("run.json");
    } catch (...) {
      // the failure itself is reported through the result
    }
  }
  if (hooks.threads > 0) omp_set_num_threads(saved_threads);
  return result;
}

}  // namespace sphdrop
