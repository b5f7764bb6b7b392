#include "sweep/local_sweep.h"

#include "core/config/run_config.h"
#include "core/run/run_driver.h"
#include "render/frame_sink.h"
#include "sweep/sweep_sheet.h"
#include "sweep/text_file.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <thread>

namespace sphdrop::sweep {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

/// A successful run of exactly this configuration already in the folder.
bool already_done(const fs::path& dir, const json& config) {
  try {
    const json run = config::read_json_file((dir / "run.json").string());
    return run.value("status", "") == "successful" && run.contains("config") && run["config"] == config;
  } catch (const std::exception&) {
    return false;
  }
}

json plan_json(const SweepPlan& plan, const json& document) {
  json points = json::array();
  for (const auto& p : plan.points)
    points.push_back({{"name", p.name}, {"label", p.label}, {"values", p.values}});
  return {{"program", "sphdrop"}, {"version", SPHDROP_VERSION}, {"sweep", document},
          {"keys", plan.keys}, {"points", points}};
}

class LocalSweep {
 public:
  LocalSweep(const SweepPlan& plan, const LocalSweepOptions& options)
      : plan_(plan), options_(options), states_(plan.points.size()) {
    for (std::size_t i = 0; i < states_.size(); ++i) states_[i].name = plan.points[i].name;
  }

  void run_all() {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int jobs = std::clamp(options_.jobs > 0 ? options_.jobs : cores, 1,
                                static_cast<int>(std::max<std::size_t>(1, plan_.points.size())));
    std::vector<std::thread> workers;
    for (int i = 0; i < jobs; ++i) workers.emplace_back([this] { work(); });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      while (finished_ < plan_.points.size()) {
        done_.wait_for(lock, std::chrono::seconds(1));
        if (options_.on_tick) {
          const auto copy = states_;
          lock.unlock();
          options_.on_tick(copy);
          lock.lock();
        }
      }
    }
    for (auto& w : workers) w.join();
  }

 private:
  void work() {
    for (;;) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= plan_.points.size()) return;
      run_point(i);
      std::lock_guard<std::mutex> lock(mutex_);
      ++finished_;
      if (options_.on_point_done) options_.on_point_done(plan_.points[i], states_[i]);
      done_.notify_all();
    }
  }

  void set_state(std::size_t i, const std::string& status, int percent, const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_[i].status = status;
    states_[i].percent = percent;
    states_[i].message = message;
  }

  void run_point(std::size_t i) {
    const SweepPoint& point = plan_.points[i];
    const fs::path dir = options_.out / point.name;
    if (already_done(dir, point.config)) {
      set_state(i, "reused", 100, "already done in " + dir.string());
      return;
    }
    set_state(i, "running", 0, "");
    const RunConfig config = RunConfig::from_json(point.config);
    std::unique_ptr<FrameSink> sink;
    std::string note;
    try {
      if (config.output.frames) sink = render::make_frame_sink(config);
    } catch (const std::exception& e) {
      note = std::string("frames disabled: ") + e.what();
    }
    RunHooks hooks;
    hooks.frames = sink.get();
    hooks.threads = std::max(1, options_.threads_per_point);
    hooks.on_progress = [this, i](const Progress& p) {
      const int pct = p.total_steps > 0 ? static_cast<int>(100 * p.step / p.total_steps) : 0;
      std::lock_guard<std::mutex> lock(mutex_);
      states_[i].percent = std::min(pct, 99);
    };
    const RunResult r = run_simulation(config, dir, hooks);
    if (r.status != RunStatus::Completed) {
      set_state(i, "failed", 0, std::string(to_string(r.failure_kind)) + ": " + r.message);
      return;
    }
    std::string analysis_error;
    if (options_.analyze) analysis_error = options_.analyze(dir);
    for (const auto& n : r.notes) note += (note.empty() ? "" : "; ") + n;
    if (!analysis_error.empty()) note += (note.empty() ? "" : "; ") + ("analyze: " + analysis_error);
    set_state(i, "successful", 100, note);
  }

  const SweepPlan& plan_;
  const LocalSweepOptions& options_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<PointState> states_;
  std::atomic<std::size_t> next_{0};
  std::size_t finished_ = 0;
};

}  // namespace

LocalSweepResult run_local_sweep(const SweepPlan& plan, const json& document,
                                 const LocalSweepOptions& options) {
  const auto t0 = Clock::now();
  fs::create_directories(options.out);
  write_text_atomic(options.out / "sweep.json", plan_json(plan, document).dump(2) + "\n");
  LocalSweep(plan, options).run_all();

  LocalSweepResult result;
  std::vector<SheetEntry> sheet;
  for (const auto& point : plan.points) {
    const fs::path dir = options.out / point.name;
    PointResult r = read_point_result(dir, point.name);
    if (r.status == "successful") ++result.successful;
    else ++result.failed;
    if (fs::exists(dir / "particles.pvd"))
      sheet.push_back({dir, point_caption(plan, point) + (r.status == "successful" ? "" : " (" + r.status + ")")});
    result.results.push_back(std::move(r));
  }
  result.summary = options.out / "summary.csv";
  write_text_atomic(result.summary, summary_csv(plan, result.results));
  try {
    if (sheet.empty()) throw std::runtime_error("no point has particle snapshots");
    result.sheet = options.out / "sheet.png";
    write_sweep_sheet(sheet, result.sheet);
  } catch (const std::exception& e) {
    result.sheet.clear();
    result.sheet_problem = e.what();
  }
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace sphdrop::sweep
