#include "jobs/sweep_assembler.h"

#include "jobs/job_service.h"
#include "jobs/log.h"
#include "sweep/summary.h"
#include "sweep/text_file.h"

#include <chrono>
#include <fstream>
#include <map>

namespace sphdrop::jobs {
namespace fs = std::filesystem;

const json& sweep_points(const JobRecord& sweep) {
  static const json none = json::array();
  return sweep.config.is_object() && sweep.config.contains("points") ? sweep.config["points"] : none;
}

std::vector<JobRecord> sweep_children(JobStore& store, const JobRecord& sweep, int max) {
  ListQuery q(Viewer::all());
  q.sweep_id = sweep.id;
  q.limit = std::max(1, max);
  std::map<std::string, JobRecord> by_id;
  for (auto& j : store.list(q).jobs) by_id.emplace(j.id, std::move(j));
  std::vector<JobRecord> ordered;
  for (const auto& p : sweep_points(sweep)) {
    const auto it = by_id.find(p.value("job", std::string()));
    if (it != by_id.end()) ordered.push_back(it->second);
  }
  return ordered;
}

sweep::SweepPlan plan_of(const JobRecord& sweep, const std::vector<JobRecord>& children) {
  sweep::SweepPlan plan;
  if (sweep.config.is_object()) {
    plan.base = sweep.config.value("base", json::object());
    for (const auto& k : sweep.config.value("keys", json::array())) plan.keys.push_back(k.get<std::string>());
  }
  std::map<std::string, const JobRecord*> by_id;
  for (const auto& c : children) by_id[c.id] = &c;
  for (const auto& p : sweep_points(sweep)) {
    sweep::SweepPoint point;
    point.name = p.value("name", std::string());
    point.label = p.value("label", std::string());
    point.values = p.value("values", json::object());
    const auto it = by_id.find(p.value("job", std::string()));
    if (it != by_id.end()) point.config = it->second->config;
    plan.points.push_back(std::move(point));
  }
  return plan;
}

SweepAssembler::SweepAssembler(JobStore& store, const ArtifactStore& artifacts, SweepHooks hooks,
                               SweepAssemblerOptions options)
    : store_(store), artifacts_(artifacts), hooks_(std::move(hooks)), options_(std::move(options)) {}

SweepAssembler::~SweepAssembler() { shutdown(); }

void SweepAssembler::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable() || stopping_) return;
  thread_ = std::thread([this] { loop(); });
}

void SweepAssembler::wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++wakeups_;
  }
  cv_.notify_all();
}

void SweepAssembler::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SweepAssembler::loop() {
  const std::string worker = options_.node + "/sweeps";
  for (;;) {
    std::uint64_t seen;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
      seen = wakeups_;
    }
    std::optional<JobRecord> sweep;
    try {
      sweep = store_.claim(ClaimRequest{worker, options_.lease_ms, {JobService::kSweepProcessId}});
    } catch (const std::exception& e) {
      log_line("sweep", std::string("cannot claim: ") + e.what());
    }
    if (sweep) {
      assemble(*sweep);
      continue;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms),
                 [&] { return stopping_ || wakeups_ != seen; });
  }
}

void SweepAssembler::assemble(const JobRecord& sweep) {
  const Lease lease = lease_of(sweep);
  const auto t0 = std::chrono::steady_clock::now();
  Outcome outcome;
  try {
    const auto children = sweep_children(store_, sweep, static_cast<int>(sweep_points(sweep).size()) + 1);
    const sweep::SweepPlan plan = plan_of(sweep, children);
    const fs::path dir = artifacts_.job_dir(sweep.id);
    fs::create_directories(dir);

    std::vector<sweep::PointResult> results;
    std::vector<fs::path> runs;
    std::string first_failure, first_kind;
    int successful = 0, failed = 0, dismissed = 0;
    std::map<std::string, const JobRecord*> by_id;
    for (const auto& c : children) by_id[c.id] = &c;
    for (const auto& p : sweep_points(sweep)) {
      const std::string id = p.value("job", std::string());
      const auto it = by_id.find(id);
      const fs::path child_dir = artifacts_.job_dir(id);
      if (it != by_id.end() && it->second->status == JobStatus::Successful && hooks_.analyze &&
          !fs::exists(child_dir / "analysis.json")) {
        const std::string error = hooks_.analyze(child_dir);
        if (!error.empty()) log_line("sweep", sweep.id + " analyze " + id + ": " + error);
        ProgressUpdate u;
        u.progress = 99;
        u.message = "analysing point " + p.value("name", std::string());
        if (!store_.heartbeat(lease, options_.lease_ms, u).held) return;  // lost: someone else has it
      }
      sweep::PointResult r = sweep::read_point_result(child_dir, id);
      if (it == by_id.end()) {
        r.status = "missing";
      } else {
        const JobRecord& c = *it->second;
        r.status = to_string(c.status);
        if (c.status != JobStatus::Successful) r.message = c.failure_reason.value_or(c.message);
        if (c.status == JobStatus::Successful) ++successful;
        else if (c.status == JobStatus::Dismissed) ++dismissed;
        else ++failed;
        if (c.status == JobStatus::Failed && first_failure.empty()) {
          first_failure = p.value("name", std::string()) + ": " + r.message;
          first_kind = c.failure_kind.value_or("internal");
        }
      }
      runs.push_back(fs::exists(child_dir / "particles.pvd") ? child_dir : fs::path());
      results.push_back(std::move(r));
    }
    sweep::write_text_atomic(dir / "summary.csv", sweep::summary_csv(plan, results));
    sweep::write_text_atomic(dir / "sweep.json", json{{"program", "sphdrop"}, {"sweep", sweep.id},
                                        {"keys", plan.keys}, {"points", sweep_points(sweep)}}
                                           .dump(2) + "\n");
    std::string sheet_note;
    if (hooks_.draw_sheet) {
      try {
        hooks_.draw_sheet(plan, runs, dir / "sheet.png");
      } catch (const std::exception& e) {
        sheet_note = std::string("; no sheet: ") + e.what();
      }
    }
    const std::string counts = std::to_string(plan.points.size()) + " points: " +
                               std::to_string(successful) + " successful, " + std::to_string(failed) +
                               " failed, " + std::to_string(dismissed) + " dismissed";
    if (successful > 0) {
      outcome.status = JobStatus::Successful;
      outcome.message = counts + sheet_note;
    } else {
      outcome.status = JobStatus::Failed;
      outcome.failure_kind = first_kind.empty() ? "input" : first_kind;
      outcome.failure_reason = "no point succeeded" + (first_failure.empty() ? "" : "; " + first_failure);
      outcome.message = "failed: " + *outcome.failure_reason;
    }
    outcome.progress = 100;
  } catch (const std::exception& e) {
    outcome.status = JobStatus::Failed;
    outcome.failure_kind = "internal";
    outcome.failure_reason = std::string("assembling the sweep's results failed: ") + e.what();
    outcome.message = "failed: " + *outcome.failure_reason;
  }
  outcome.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    if (store_.finish(lease, outcome))
      log_line("job", sweep.id + " " + to_string(outcome.status) + " " + outcome.message);
  } catch (const std::exception& e) {
    log_line("sweep", sweep.id + " cannot record the end: " + e.what());
  }
}

}  // namespace sphdrop::jobs
