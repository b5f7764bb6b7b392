#include "server/documents.h"

#include "core/config/schema.h"
#include "server/input_schema.h"
#include "server/openapi.h"
#include "server/sweep_documents.h"

#include <cctype>
#include <cstdio>
#include <map>

namespace sphdrop::server {

using jobs::JobRecord;
using jobs::JobStatus;

namespace {

json link(const std::string& href, const std::string& rel, const std::string& type,
          const std::string& title = "") {
  json l = {{"href", href}, {"rel", rel}, {"type", type}};
  if (!title.empty()) l["title"] = title;
  return l;
}

const char* kJson = "application/json";

// Titles of the run configuration's top-level groups (the keys themselves and everything
// inside them come from the schema).
const std::map<std::string, std::string>& group_titles() {
  static const std::map<std::string, std::string> t = {
      {"dimension", "Spatial dimension"},
      {"fluid", "van der Waals fluid: EOS constants, viscosities, heat conductivity"},
      {"initial", "Initial state: lattice, temperature, deformation, or a previous job"},
      {"kernel", "Kernels: pilot smoothing length, adaptive kernel estimation, cohesion range"},
      {"physics", "Form of the energy equation"},
      {"time", "Time step, number of steps, integrator"},
      {"output", "Energy log, snapshots, frames and checkpoints"},
  };
  return t;
}

}  // namespace

const std::vector<DeclaredOutput>& declared_outputs() {
  static const std::vector<DeclaredOutput> list = {
      {"energy_log", "Energy log (energy.csv), one row per diagnostic step", "text/csv", "energy.csv"},
      {"snapshots", "Particle snapshots: particles.pvd time series of .vtp files (count: how many)",
       "application/xml", "particles.pvd"},
      {"final_snapshot", "The last particle snapshot (.vtp)", "application/xml", nullptr},
      {"frames", "Listing of the rendered frames (frames/frame_NNNNN.png; count: how many)",
       "application/json", nullptr},
      {"run", "run.json: normalised configuration, units, versions", "application/json", "run.json"},
      {"checkpoint", "Final state (checkpoint.bin); continue with initial.from_job",
       "application/octet-stream", "checkpoint.bin"},
      {"movie", "The frames as an H.264 movie (movie.mp4)", "video/mp4", "movie.mp4"},
      {"archive", "Every output file in one ZIP archive (outputs.zip)", "application/zip", nullptr},
  };
  return list;
}

std::string encode_path(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string encode_query(const std::string& value) {
  std::string s = encode_path(value);
  std::string out;
  for (char c : s) out += c == '/' ? std::string("%2F") : std::string(1, c);
  return out;
}

json landing_page(const std::string& base) {
  return {
      {"title", "sphdrop"},
      {"description",
       "SPH simulations of van der Waals liquid drops (Sigalotti, Daza & Donoso 2006) as an "
       "OGC API - Processes service: submit a run configuration, poll the job, download the "
       "energy log, particle snapshots and frames."},
      {"links",
       json::array({link(base + "/", "self", kJson, "this document"),
                    link(base + "/openapi.json", "service-desc", kOpenApiMediaType, "API definition"),
                    link(base + "/conformance", std::string(ogc::kRel) + "conformance", kJson,
                         "conformance classes"),
                    link(base + "/processes", std::string(ogc::kRel) + "processes", kJson,
                         "processes"),
                    link(base + "/jobs", std::string(ogc::kRel) + "job-list", kJson, "jobs"),
                    link(base + "/service-info", "describedby", kJson,
                         "service information and limits"),
                    link(base + "/health", "status", kJson, "liveness")})},
  };
}

json conformance() {
  json list = json::array();
  for (const char* c : {"core", "ogc-process-description", "json", "oas30", "job-list", "dismiss"})
    list.push_back(std::string(ogc::kConf) + c);
  return {{"conformsTo", list}};
}

json process_summary(const std::string& base) {
  const std::string self = base + "/processes/" + jobs::JobService::kProcessId;
  return {{"id", jobs::JobService::kProcessId},
          {"version", "1.0.0"},
          {"title", "SPH liquid drop"},
          {"description",
           "Runs one 2-D or 3-D smoothed-particle-hydrodynamics simulation of a van der Waals "
           "liquid drop (ADKE kernels, cohesive pressure, viscosity, heat conduction)."},
          {"keywords", json::array({"SPH", "van der Waals", "liquid drop", "simulation"})},
          {"jobControlOptions", json::array({"async-execute", "dismiss"})},
          {"outputTransmission", json::array({"reference"})},
          {"links", json::array({link(self, "self", kJson, "process description"),
                                 link(self + "/execution", std::string(ogc::kRel) + "execute",
                                      kJson, "execute (POST)")})}};
}

json process_list(const std::string& base) {
  return {{"processes", json::array({process_summary(base), sweep_process_summary(base)})},
          {"links", json::array({link(base + "/processes", "self", kJson)})}};
}

json process_description(const std::string& base) {
  json d = process_summary(base);
  const json schema = service_input_schema_oas30();
  json inputs = json::object();
  for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) {
    const auto title = group_titles().find(it.key());
    json in = {{"title", title != group_titles().end() ? title->second : it.key()},
               {"minOccurs", 0},
               {"maxOccurs", 1},
               {"schema", *it}};
    if (it->contains("description")) in["description"] = (*it)["description"];
    inputs[it.key()] = in;
  }
  d["inputs"] = inputs;
  json outputs = json::object();
  for (const auto& o : declared_outputs())
    outputs[o.id] = {{"title", o.title}, {"schema", {{"type", "string"}, {"contentMediaType", o.media_type}}}};
  d["outputs"] = outputs;
  // The whole run configuration as one JSON Schema (2020-12), for clients that validate the body.
  d["x-inputs-schema"] = service_input_schema();
  return d;
}

json status_info(const JobRecord& j, const std::string& base) {
  const std::string self = base + "/jobs/" + j.id;
  json s = {{"jobID", j.id},
            {"processID", j.process_id},
            {"type", "process"},
            {"status", jobs::to_string(j.status)},
            {"message", j.message},
            {"created", jobs::format_time(j.created)},
            {"updated", jobs::format_time(j.updated)},
            {"progress", j.status == JobStatus::Successful ? 100 : j.progress}};
  if (j.started) s["started"] = jobs::format_time(*j.started);
  if (j.finished) s["finished"] = jobs::format_time(*j.finished);
  if (j.status == JobStatus::Running && j.eta_seconds) {
    s["eta_seconds"] = static_cast<long>(*j.eta_seconds + 0.5);
    s["eta_note"] = "estimate from the recent step rate";
  }
  s["sim"] = j.sim.is_object() ? j.sim : json::object();
  s["sim"]["particles"] = j.sim.is_object() && j.sim.contains("particles") ? j.sim["particles"]
                                                                            : json(j.particles);
  s["sim"]["total_steps"] = j.steps;
  s["wall_seconds"] = j.wall_seconds;
  s["attempts"] = j.attempts;
  if (j.cancel_requested && j.status == JobStatus::Running) {  // until its worker has stopped
    s["cancelling"] = true;
    s["message"] = "cancelling";
  }
  s["tags"] = j.tags;
  if (j.parent_id) s["from_job"] = *j.parent_id;
  if (j.status == JobStatus::Failed)
    s["failure"] = {{"kind", j.failure_kind.value_or("internal")},
                    {"reason", j.failure_reason.value_or(j.message)}};
  json links = json::array({link(self, "self", kJson, "this job"),
                            link(self + "/results", std::string(ogc::kRel) + "results", kJson,
                                 "results"),
                            link(self + "/outputs", "related", kJson, "output files (any state)"),
                            link(self + "/log", "log", "text/plain", "the job's log")});
  if (j.parent_id)
    links.push_back(link(base + "/jobs/" + *j.parent_id, "derived-from", kJson, "parent job"));
  s["links"] = links;
  return s;
}

json output_entry(const jobs::OutputEntry& e, const std::string& job_href) {
  json o = {{"name", e.name},
            {"kind", e.kind},
            {"media_type", e.media_type},
            {"bytes", e.bytes},
            {"href", job_href + "/outputs/" + encode_path(e.name)}};
  if (e.step) o["step"] = *e.step;
  return o;
}

json results_document(const JobRecord& j, const std::vector<jobs::OutputEntry>& outputs,
                      const std::string& base) {
  const std::string job_href = base + "/jobs/" + j.id;
  auto file_link = [&](const jobs::OutputEntry& e) {
    return json{{"href", job_href + "/outputs/" + encode_path(e.name)}, {"type", e.media_type}};
  };
  long frames = 0, snapshots = 0;
  const jobs::OutputEntry* last_snapshot = nullptr;
  std::map<std::string, json> found;  // declared output id -> link
  for (const auto& e : outputs) {
    if (e.kind == "frame") ++frames;
    if (e.kind == "snapshot") {
      ++snapshots;
      last_snapshot = &e;
    }
    for (const auto& o : declared_outputs())
      if (o.file && e.name == o.file) found[o.id] = file_link(e);
  }
  if (last_snapshot) found["final_snapshot"] = file_link(*last_snapshot);
  if (found.count("snapshots")) found["snapshots"]["count"] = snapshots;
  found["archive"] = {{"href", job_href + "/outputs.zip"}};
  found["frames"] = {{"href", job_href + "/outputs?kind=frame"}, {"type", kJson}, {"count", frames}};
  json r = json::object();
  for (const auto& o : declared_outputs()) {  // only declared outputs, with the declared type
    auto it = found.find(o.id);
    if (it == found.end()) continue;
    it->second["type"] = o.media_type;
    r[o.id] = it->second;
  }
  return r;
}

json service_info(const std::string& base, const ServiceFacts& f) {
  json mapping = json::array();
  auto row = [&](const char* ours, const char* wes, const char* slurm, const char* inductiva) {
    mapping.push_back({{"status", ours}, {"wes", wes}, {"slurm", slurm}, {"inductiva", inductiva}});
  };
  row("accepted", "QUEUED / INITIALIZING", "PENDING", "In Queue");
  row("running", "RUNNING (CANCELING while message is \"cancelling\")", "RUNNING",
      "In Progress / Pending Kill");
  row("successful", "COMPLETE", "COMPLETED", "Success");
  row("failed", "EXECUTOR_ERROR (input, numerical, timeout) / SYSTEM_ERROR (resource, internal)",
      "FAILED / TIMEOUT / OUT_OF_MEMORY / NODE_FAIL", "Failed / Runtime Error / Timed Out");
  row("dismissed", "CANCELED", "CANCELLED", "Killed");
  return {
      {"id", "org.sphdrop.service"},
      {"name", "sphdrop"},
      {"type", {{"group", "org.ogc"}, {"artifact", "ogcapi-processes"}, {"version", "1.0"}}},
      {"description", "SPH liquid-drop simulations as OGC API - Processes jobs"},
      {"organization", {{"name", "sphdrop"}, {"url", base + "/"}}},
      {"version", SPHDROP_VERSION},
      {"core_version", SPHDROP_VERSION},
      {"limits",
       {{"max_body_bytes", f.limits.max_body_bytes},
        {"max_particles_per_job", f.limits.max_particles},
        {"max_particle_steps_per_job", f.limits.max_particle_steps},
        {"max_queued_jobs", f.limits.max_queued},
        {"max_wall_seconds_per_job", f.limits.max_wall_seconds},
        {"max_job_bytes", f.limits.max_job_bytes},
        {"max_frame_pixels", f.limits.max_frame_pixels},
        {"max_frame_paint", f.limits.max_frame_paint},
        {"max_render_pixels", f.limits.max_render_pixels},
        {"min_free_bytes", f.limits.min_free_bytes},
        {"quota_queued_per_principal", f.limits.owner_max_queued},
        {"quota_active_per_principal", f.limits.owner_max_active},
        {"quota_bytes_per_principal", f.limits.owner_max_bytes},
        {"max_concurrent_jobs", f.workers},
        {"threads_per_job", f.threads_per_job},
        {"http_threads", f.http_threads},
        {"max_connections", f.http_threads},
        {"max_json_depth", f.max_json_depth},
        {"max_header_bytes", f.max_header_bytes},
        {"max_header_fields", f.max_header_fields},
        {"idle_timeout_seconds", f.idle_timeout_seconds},
        {"head_timeout_seconds", f.head_timeout_seconds},
        {"request_timeout_seconds", f.request_timeout_seconds},
        {"request_body", "application/json with Content-Length; chunked (411) and "
                         "Content-Encoding (415) request bodies are refused"}}},
      {"queue",
       {{"accepted", f.queued},
        {"running", f.running},
        {"workers", f.workers},
        {"workers_alive", f.workers_alive},
        {"workers_busy", f.workers_busy}}},
      {"auth",
       {{"required", f.auth_required},
        {"scheme", "bearer"},
        {"header", "Authorization: Bearer <token>"},
        {"open_endpoints", json::array({"/health"})}}},
      {"idempotency",
       {{"header", "Idempotency-Key"},
        {"retention_hours", 24},
        {"replay", "same key and body: the original job, 201 with Idempotency-Replayed: true"},
        {"conflict", "same key, different body: 422"}}},
      {"status_mapping", mapping},
      {"failure_kinds", json::array({"input", "numerical", "resource", "timeout", "internal"})},
      {"links", json::array({link(base + "/service-info", "self", kJson),
                             link(base + "/", "service", kJson, "landing page")})},
  };
}

}  // namespace sphdrop::server
