#include "jobs/job_service.h"

#include "core/config/run_config.h"
#include "jobs/log.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sphdrop::jobs {

namespace {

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

}  // namespace

JobService::JobService(JobStore& store, const ArtifactStore& artifacts, Limits limits)
    : store_(store), artifacts_(artifacts), limits_(limits), rng_(std::random_device{}()) {}

std::string JobService::new_id() {
  std::lock_guard<std::mutex> lock(rng_mutex_);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng_()));
  return buf;
}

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
        else if (!it->is_string() || it->get<std::string>().size() > 256)
          problems.push_back({ptr, "must be a string of at most 256 characters"});
      }
      if (problems.empty()) tags = req.tags;
    }
  }

  if (!req.inputs.is_object()) {
    problems.push_back({"/inputs", req.inputs.is_null() ? "required: the run configuration"
                                                        : "must be an object: the run configuration"});
    return out;
  }
  auto schema_problems = config::validate(req.inputs, "/inputs");
  problems.insert(problems.end(), schema_problems.begin(), schema_problems.end());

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
    if (!is_job_id(pid) || !(parent = store_.get(pid, Viewer::all()))) {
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

  // Limits, checked on whatever could be read so that they are reported with the rest.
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
  if (particles > 0 && !has_problem_at(problems, "/inputs/time/steps")) {
    const json* st = find_path(req.inputs, {"time", "steps"});
    const double steps = st ? st->get<double>() : config::defaults()["time"]["steps"].get<double>();
    if (particles <= static_cast<double>(limits_.max_particles) &&
        particles * steps > limits_.max_particle_steps)
      problems.push_back({"/inputs/time/steps",
                          "particles x steps = " + format_count(particles * steps) +
                              " exceeds this service's limit of " +
                              format_count(limits_.max_particle_steps)});
  }
  if (!problems.empty()) return out;

  // Valid: normalise, keep the request canonical, resolve the chain into from_checkpoint.
  NewJob job;
  job.id = new_id();
  job.process_id = kProcessId;
  json normalised = config::normalise(req.inputs);
  job.request = {{"inputs", normalised}, {"tags", tags}};
  if (req.extra.is_object()) job.request.update(req.extra);
  json cfg = normalised;
  if (parent) {
    job.parent_id = parent->id;
    cfg["initial"]["from_job"] = nullptr;
    cfg["initial"]["from_checkpoint"] =
        std::filesystem::absolute(artifacts_.job_dir(parent->id) / "checkpoint.bin").string();
  }
  const RunConfig run = RunConfig::from_json(cfg);  // the exact document the worker will run
  job.config = run.normalised;
  job.tags = tags;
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
  const SubmitResult r = store_.submit(job, limits);
  switch (r.outcome) {
    case SubmitResult::Outcome::Created:
      out.kind = SubmitResponse::Kind::Created;
      out.job = r.job;
      log_line("job", job.id + " accepted particles=" + std::to_string(job.particles) +
                          " steps=" + std::to_string(job.steps) +
                          (parent ? " from_job=" + parent->id : std::string()));
      if (on_submitted_) on_submitted_();
      break;
    case SubmitResult::Outcome::Replayed:
      out.kind = SubmitResponse::Kind::Replayed;
      out.job = r.job;
      break;
    case SubmitResult::Outcome::KeyConflict: out.kind = SubmitResponse::Kind::KeyConflict; break;
    case SubmitResult::Outcome::QueueFull: out.kind = SubmitResponse::Kind::QueueFull; break;
    case SubmitResult::Outcome::OwnerQueuedQuota:
    case SubmitResult::Outcome::OwnerActiveQuota:
      throw std::logic_error("job store refused an owner quota that was not set");
  }
  return out;
}

std::optional<JobRecord> JobService::cancel(const std::string& id) {
  if (!is_job_id(id)) return std::nullopt;
  const auto before = store_.get(id, Viewer::all());
  if (!before) return std::nullopt;
  if (is_final(before->status)) return before;
  auto after = store_.request_cancel(id, Viewer::all());
  if (after && !before->cancel_requested) {
    log_line("job", id + (after->status == JobStatus::Dismissed ? " dismissed before it started"
                                                                 : " cancel requested"));
  }
  if (after && after->status == JobStatus::Running && on_cancel_) on_cancel_(id);
  return after;
}

}  // namespace sphdrop::jobs
