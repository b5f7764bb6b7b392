#include "jobs/job_service.h"

#include "core/config/run_config.h"
#include "core/run/work_estimate.h"
#include "jobs/disk_reserve.h"
#include "jobs/log.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sphdrop::jobs {

namespace {

/// Tags are echoed into logs, pages and PostgreSQL's jsonb (which refuses U+0000).
bool has_control_character(const std::string& text) {
  for (unsigned char c : text)
    if (c < 0x20 || c == 0x7f) return true;
  return false;
}

const json* find_path(const json& doc, std::initializer_list<const char*> path) {
  const json* node = &doc;
  for (const char* key : path) {
    if (!node->is_object()) return nullptr;
    auto it = node->find(key);
    if (it == node->end()) return nullptr;
    node = &*it;
  }
  return node;
}

bool has_problem_at(const std::vector<config::Problem>& problems, const std::string& prefix) {
  for (const auto& p : problems)
    if (p.pointer.rfind(prefix, 0) == 0) return true;
  return false;
}

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string format_count(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// "<what> = <value> exceeds this service's limit of <limit> (<name>)".
std::string over_limit(const std::string& what, const std::string& value, const std::string& limit,
                       const char* name) {
  return what + " = " + value + " exceeds this service's limit of " + limit + " (" + name + ")";
}

}  // namespace

JobService::JobService(JobStore& store, const ArtifactStore& artifacts, Limits limits)
    : store_(store), artifacts_(artifacts), limits_(limits) {}

std::string JobService::request_hash(const json& canonical_request) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : canonical_request.dump()) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void JobService::settle(const SubmitResult& r, const std::string& principal,
                        const std::string& accepted_line, SubmitResponse& out) {
  switch (r.outcome) {
    case SubmitResult::Outcome::Created:
      out.kind = SubmitResponse::Kind::Created;
      out.job = r.job;
      log_line("job", accepted_line);
      if (on_submitted_) on_submitted_();
      return;
    case SubmitResult::Outcome::Replayed:
      out.kind = SubmitResponse::Kind::Replayed;
      out.job = r.job;
      return;
    case SubmitResult::Outcome::KeyConflict: out.kind = SubmitResponse::Kind::KeyConflict; return;
    case SubmitResult::Outcome::QueueFull: out.kind = SubmitResponse::Kind::QueueFull; return;
    case SubmitResult::Outcome::OwnerQueuedQuota:
      out.kind = SubmitResponse::Kind::QuotaExceeded;
      out.problems.push_back({"", principal + " has " + std::to_string(limits_.owner_max_queued) +
                                      " accepted jobs, its quota (owner_max_queued); retry when "
                                      "one has started"});
      return;
    case SubmitResult::Outcome::OwnerActiveQuota:
      out.kind = SubmitResponse::Kind::QuotaExceeded;
      out.problems.push_back({"", principal + " has " + std::to_string(limits_.owner_max_active) +
                                      " accepted and running jobs, its quota (owner_max_active); "
                                      "retry when one has finished"});
      return;
  }
}

SubmitResponse JobService::submit(const SubmitRequest& req) {
  SubmitResponse out;
  auto& problems = out.problems;
  problems = req.envelope_problems;

  // tags: a flat object of short strings, echoed in every statusInfo
  json tags = json::object();
  if (!req.tags.is_null()) {
    if (!req.tags.is_object()) {
      problems.push_back({"/tags", "must be an object of strings"});
    } else if (req.tags.size() > 32) {
      problems.push_back({"/tags", "at most 32 tags"});
    } else {
      for (auto it = req.tags.begin(); it != req.tags.end(); ++it) {
        const std::string ptr = "/tags/" + escape_pointer_token(it.key());
        if (it.key().empty() || it.key().size() > 64)
          problems.push_back({ptr, "tag names must have 1 to 64 characters"});
        else if (has_control_character(it.key()))
          problems.push_back({ptr, "tag names must not hold control characters"});
        else if (!it->is_string() || it->get<std::string>().size() > 256)
          problems.push_back({ptr, "must be a string of at most 256 characters"});
        else if (has_control_character(it->get<std::string>()))
          problems.push_back({ptr, "must not hold control characters (U+0000 to U+001F, U+007F)"});
      }
      if (problems.empty()) tags = req.tags;
    }
  }

  if (!req.inputs.is_object()) {
    problems.push_back({"/inputs", req.inputs.is_null() ? "required: the run configuration"
                                                        : "must be an object: the run configuration"});
    return out;
  }
  config::Checked checked = config::check(req.inputs, "/inputs");  // the one validation
  problems.insert(problems.end(), checked.problems.begin(), checked.problems.end());

  // The service never reads server-side paths named by clients: runs chain by job ID.
  if (const json* cp = find_path(req.inputs, {"initial", "from_checkpoint"}); cp && !cp->is_null())
    problems.push_back({"/inputs/initial/from_checkpoint",
                        "not accepted by the service; use initial.from_job with a jobID"});

  // Resolve from_job: a successful job of this service with a final checkpoint.
  std::optional<JobRecord> parent;
  if (const json* fj = find_path(req.inputs, {"initial", "from_job"});
      fj && fj->is_string() && !fj->get<std::string>().empty()) {
    const std::string pid = fj->get<std::string>();
    const std::string ptr = "/inputs/initial/from_job";
    std::filesystem::path cp;
    if (!is_job_id(pid)) {
      problems.push_back({ptr, "not a jobID of this service"});
    } else if (!(parent = store_.get(pid, Viewer::of(req.principal, req.admin)))) {
      problems.push_back({ptr, "no such job: " + pid});
    } else if (parent->status != JobStatus::Successful) {
      problems.push_back({ptr, "job " + pid + " is " + to_string(parent->status) +
                                   "; only a successful job can be continued"});
      parent.reset();
    } else if (!std::filesystem::is_regular_file(artifacts_.job_dir(pid) / "checkpoint.bin")) {
      problems.push_back({ptr, "job " + pid + " has no final checkpoint.bin"});
      parent.reset();
    }
  }

  // The particle limit, checked on whatever could be read so that it is reported with the rest.
  double particles = 0;
  if (parent) {
    particles = static_cast<double>(parent->particles);
  } else if (!has_problem_at(problems, "/inputs/initial/lattice") &&
             !has_problem_at(problems, "/inputs/dimension")) {
    const json* lat = find_path(req.inputs, {"initial", "lattice"});
    const json lattice = lat ? *lat : config::defaults()["initial"]["lattice"];
    particles = 1;
    for (const auto& side : lattice) particles *= side.get<double>();
    if (particles > static_cast<double>(limits_.max_particles))
      problems.push_back({"/inputs/initial/lattice",
                          format_count(particles) + " particles exceed this service's limit of " +
                              std::to_string(limits_.max_particles)});
  }
  if (!problems.empty()) return out;

  // Valid: normalise and keep the request canonical. A chained job keeps from_job (a job ID);
  // the worker finds the other job's checkpoint, so no server path is ever in its documents.
  json normalised = std::move(checked.normalised);  // validated once, by check() above
  const RunConfig run = RunConfig::from_normalised(normalised);  // the document the worker runs
  if (parent) {
    const json parent_dimension = parent->config.value("dimension", json(2));
    if (parent_dimension != normalised["dimension"])
      problems.push_back({"/inputs/dimension",
                          "job " + parent->id + " is a " + parent_dimension.dump() +
                              "-D run; a job continuing it must have the same dimension"});
  }
  check_work(run, static_cast<long>(particles), problems);
  if (!problems.empty()) return out;
  if (const auto free = free_bytes(artifacts_.root()); free < limits_.min_free_bytes) {
    out.kind = SubmitResponse::Kind::InsufficientStorage;
    out.problems.push_back({"", "the service's disk has " + format_bytes(static_cast<double>(free)) +
                                    " free, less than the " +
                                    format_bytes(static_cast<double>(limits_.min_free_bytes)) +
                                    " it keeps for running jobs (min_free_bytes)"});
    return out;
  }

  if (const auto quota = check_owner_disk(req.principal, run, particles)) {
    out.kind = SubmitResponse::Kind::QuotaExceeded;
    out.problems.push_back({"", *quota});
    return out;
  }

  NewJob job;
  job.id = new_job_id();
  job.process_id = kProcessId;
  job.request = {{"inputs", normalised}, {"tags", tags}};
  if (req.extra.is_object()) job.request.update(req.extra);
  job.config = run.normalised;
  job.tags = tags;
  if (parent) job.parent_id = parent->id;
  job.particles = parent ? parent->particles : run.particle_count();
  job.steps = run.steps;
  job.owner = req.principal;
  if (req.idempotency_key)
    job.idempotency = NewJob::Key{req.principal, *req.idempotency_key, request_hash(job.request)};

  if (req.prepare_only) {
    out.kind = SubmitResponse::Kind::Prepared;
    out.prepared = std::move(job);
    return out;
  }
  SubmitLimits limits;
  limits.max_queued = limits_.max_queued;
  limits.owner_max_queued = limits_.owner_max_queued;
  limits.owner_max_active = limits_.owner_max_active;
  SubmitResult r;
  try {
    r = store_.submit(job, limits);
  } catch (const StoreError&) {
    if (free_bytes(artifacts_.root()) >= limits_.min_free_bytes) throw;
    out.kind = SubmitResponse::Kind::InsufficientStorage;
    out.problems.push_back({"", "the job store cannot be written: the service's disk is full"});
    return out;
  }
  settle(r, req.principal,
         job.id + " accepted particles=" + std::to_string(job.particles) + " steps=" +
             std::to_string(job.steps) + (parent ? " from_job=" + parent->id : std::string()),
         out);
  return out;
}

void JobService::check_work(const RunConfig& run, long particles,
                            std::vector<config::Problem>& problems) const {
  const WorkEstimate w = estimate_work(run, particles);
  const double n = static_cast<double>(particles);

  // Every time step of every phase counts; the deformation's steps are charged where they are set.
  const double particle_steps = n * static_cast<double>(w.total_steps());
  if (particle_steps > limits_.max_particle_steps) {
    const bool deforming = w.deformation_steps > w.run_steps;
    const std::string where =
        !deforming ? "/inputs/time/steps"
        : run.initial.deformation == DeformationMethod::Impulse ? "/inputs/initial/deformation"
                                                                 : "/inputs/initial/deformation_relax_steps";
    problems.push_back({where, over_limit("particles x steps (" + format_count(n) + " x (" +
                                              std::to_string(w.deformation_steps) + " deformation + " +
                                              std::to_string(w.run_steps) + " run))",
                                          format_count(particle_steps),
                                          format_count(limits_.max_particle_steps), "max_particle_steps")});
  }

  // Outputs: charged to the output that writes the most.
  if (w.output_bytes() > limits_.max_job_bytes) {
    struct Part { double bytes; const char* pointer; const char* name; };
    const Part parts[] = {{w.snapshot_bytes, "/inputs/output/snapshot_every", "snapshots"},
                          {w.checkpoint_bytes, "/inputs/output/keep_checkpoints", "checkpoints"},
                          {w.frame_bytes, "/inputs/output/frame_every", "frames"},
                          {w.energy_bytes, "/inputs/output/energy_every", "energy log"}};
    const Part* top = &parts[0];
    for (const auto& p : parts)
      if (p.bytes > top->bytes) top = &p;
    std::ostringstream what;
    what << "estimated output bytes (snapshots " << format_bytes(w.snapshot_bytes) << ", checkpoints "
         << format_bytes(w.checkpoint_bytes) << ", frames " << format_bytes(w.frame_bytes)
         << ", energy log " << format_bytes(w.energy_bytes) << "; most from " << top->name << ")";
    problems.push_back({top->pointer, over_limit(what.str(), format_bytes(w.output_bytes()),
                                                 format_bytes(limits_.max_job_bytes), "max_job_bytes")});
  }

  // Rendering: the canvas, the discs on one frame, all frames.
  if (w.frames == 0) return;
  if (w.frame_pixels > limits_.max_frame_pixels)
    problems.push_back({"/inputs/output/frame/width",
                        over_limit("frame pixels (" + std::to_string(run.output.frame.width) + " x " +
                                       std::to_string(run.output.frame.height) + ")",
                                   format_count(w.frame_pixels), format_count(limits_.max_frame_pixels),
                                   "max_frame_pixels")});
  else if (w.frame_paint_pixels > limits_.max_frame_paint)
    problems.push_back({"/inputs/output/frame/particle_radius",
                        over_limit("estimated pixels painted per frame (" + format_count(n) +
                                       " discs of " + format_count(std::round(w.disc_pixels)) +
                                       " pixels on " + format_count(w.frame_pixels) + ")",
                                   format_count(w.frame_paint_pixels),
                                   format_count(limits_.max_frame_paint), "max_frame_paint")});
  else if (w.render_pixels() > limits_.max_render_pixels)
    problems.push_back({"/inputs/output/frame_every",
                        over_limit("estimated pixels painted over the run (" + std::to_string(w.frames) +
                                       " frames of " + format_count(w.frame_paint_pixels) + ")",
                                   format_count(w.render_pixels()),
                                   format_count(limits_.max_render_pixels), "max_render_pixels")});
}

std::optional<std::string> JobService::check_owner_disk(const std::string& owner, const RunConfig& run,
                                                        double particles) {
  if (limits_.owner_max_bytes <= 0) return std::nullopt;
  const double used = owner_disk_usage(owner);
  const double adding = estimate_work(run, static_cast<long>(particles)).output_bytes();
  if (used + adding <= limits_.owner_max_bytes) return std::nullopt;
  return owner + "'s jobs take " + format_bytes(used) + " and this one may write " +
         format_bytes(adding) + ", over its disk quota of " + format_bytes(limits_.owner_max_bytes) +
         " (owner_max_bytes); delete finished jobs to make room";
}

double JobService::owner_disk_usage(const std::string& owner) {
  double total = 0;
  ListQuery q(Viewer::of(owner));
  q.limit = 1000;
  for (;;) {
    const ListPage page = store_.list(q);
    for (const auto& j : page.jobs) total += static_cast<double>(artifacts_.disk_usage(j.id));
    if (!page.next_before) return total;
    q.before_seq = page.next_before;
  }
}

std::optional<JobRecord> JobService::get(const std::string& id, const Viewer& viewer) {
  if (!is_job_id(id)) return std::nullopt;
  return store_.get(id, viewer);
}

std::optional<Tombstone> JobService::tombstone(const std::string& id, const Viewer& viewer) {
  if (!is_job_id(id)) return std::nullopt;
  return store_.tombstone(id, viewer);
}

std::optional<long> JobService::queue_position(const std::string& id, const Viewer& viewer) {
  if (!is_job_id(id)) return std::nullopt;
  return store_.queue_position(id, viewer);
}

std::optional<JobRecord> JobService::cancel(const std::string& id, const Viewer& viewer) {
  if (!is_job_id(id)) return std::nullopt;
  const auto before = store_.get(id, viewer);
  if (!before) return std::nullopt;
  if (is_final(before->status)) return before;
  auto after = store_.request_cancel(id, viewer);
  if (after && !before->cancel_requested) {
    log_line("job", id + (after->status == JobStatus::Dismissed ? " dismissed before it started"
                                                                 : " cancel requested"));
  }
  if (after && after->status == JobStatus::Running && on_cancel_) on_cancel_(id);
  return after;
}

DismissResult JobService::dismiss(const std::string& id, const Viewer& viewer) {
  DismissResult out;
  if (!is_job_id(id)) return out;
  const auto job = store_.get(id, viewer);
  if (!job) {
    if (store_.tombstone(id, viewer)) out.outcome = DismissResult::Outcome::Gone;
    return out;
  }
  if (!is_final(job->status)) {
    out.outcome = DismissResult::Outcome::Cancelled;
    out.job = cancel(id, viewer);
    if (!out.job) out.outcome = DismissResult::Outcome::NotFound;
    return out;
  }
  const RemoveResult r = store_.remove(id, viewer);
  switch (r.outcome) {
    case RemoveResult::Outcome::Removed:
      remove_folders(r.removed, "removed by its owner");
      out.outcome = DismissResult::Outcome::Removed;
      out.job = job;
      break;
    case RemoveResult::Outcome::NotFinal: out.outcome = DismissResult::Outcome::Busy; break;
    case RemoveResult::Outcome::NotFound: out.outcome = DismissResult::Outcome::NotFound; break;
  }
  return out;
}

int JobService::purge_finished(Millis finished_before) {
  constexpr int kBatch = 100;
  int total = 0;
  for (;;) {
    const auto ids = store_.purge_finished(finished_before, kBatch);
    remove_folders(ids, "retention");
    total += static_cast<int>(ids.size());
    if (static_cast<int>(ids.size()) < kBatch) return total;
  }
}

void JobService::remove_folders(const std::vector<std::string>& ids, const std::string& why) {
  for (const auto& id : ids) {
    if (artifacts_.remove(id))
      log_line("job", id + " removed (" + why + ")");
    else
      log_line("job", id + " removed (" + why + "), but its folder could not be deleted");
  }
}

}  // namespace sphdrop::jobs
