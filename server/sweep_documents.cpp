#include "server/sweep_documents.h"

#include "jobs/job_service.h"
#include "jobs/sweep_assembler.h"
#include "server/documents.h"

#include <map>

namespace sphdrop::server {

namespace {

using jobs::JobRecord;
using jobs::JobStatus;

const char* const kJsonType = "application/json";

json link_to(const std::string& href, const std::string& rel, const std::string& type,
             const std::string& title) {
  return {{"href", href}, {"rel", rel}, {"type", type}, {"title", title}};
}

json file_output(const char* title, const char* media) {
  return {{"title", title}, {"schema", {{"type", "string"}, {"contentMediaType", media}}}};
}

}  // namespace

json sweep_process_summary(const std::string& base) {
  const std::string self = base + "/processes/" + jobs::JobService::kSweepProcessId;
  return {{"id", jobs::JobService::kSweepProcessId},
          {"version", "1.0.0"},
          {"title", "SPH liquid drop: parameter sweep"},
          {"description",
           "Runs one sph-drop job per point of a parameter study (a list of override sets and/or "
           "a grid over configuration keys) and assembles summary.csv, a combined figure sheet "
           "and links to the children. Cancelling the sweep cancels its children."},
          {"keywords", json::array({"SPH", "parameter sweep", "parameter study"})},
          {"jobControlOptions", json::array({"async-execute", "dismiss"})},
          {"outputTransmission", json::array({"reference"})},
          {"links", json::array({link_to(self, "self", kJsonType, "process description"),
                                 link_to(self + "/execution", std::string(ogc::kRel) + "execute",
                                         kJsonType, "execute (POST)")})}};
}

json sweep_process_description(const std::string& base, const json& run_schema) {
  json d = sweep_process_summary(base);
  d["inputs"] = {
      {"base", {{"title", "Base run configuration"},
                {"description", "The configuration every point starts from (keys left out take "
                                "their defaults); the sph-drop process's inputs as one object."},
                {"minOccurs", 0}, {"maxOccurs", 1}, {"schema", run_schema}}},
      {"points", {{"title", "Override sets"},
                  {"description", "One point per object: dotted configuration keys and their "
                                  "values, e.g. {\"kernel.adke.k\": 0.9}. Crossed with `vary` "
                                  "when both are given."},
                  {"minOccurs", 0}, {"maxOccurs", 1},
                  {"schema", {{"type", "array"}, {"minItems", 1},
                              {"items", {{"type", "object"}}}}}}},
      {"vary", {{"title", "Grid"},
                {"description", "Dotted keys and the values each takes; every combination is a "
                                "point (keys in alphabetical order, the first varying slowest)."},
                {"minOccurs", 0}, {"maxOccurs", 1},
                {"schema", {{"type", "object"},
                            {"additionalProperties", {{"type", "array"}, {"minItems", 1}}}}}}}};
  d["outputs"] = {
      {"summary", file_output("summary.csv: one row per point (varied values, status, final "
                              "diagnostics, analysis numbers)", "text/csv")},
      {"sheet", file_output("sheet.png: every point's final drop in one figure", "image/png")},
      {"children", {{"title", "The point jobs (sph-drop), with links"},
                    {"schema", {{"type", "array"}, {"items", {{"type", "object"}}}}}}}};
  return d;
}

void add_sweep_status(json& s, const JobRecord& sweep, const std::vector<JobRecord>& children,
                      const std::string& base) {
  std::map<std::string, const JobRecord*> by_id;
  for (const auto& c : children) by_id[c.id] = &c;
  json counts = {{"accepted", 0}, {"running", 0}, {"successful", 0}, {"failed", 0}, {"dismissed", 0}};
  json listed = json::array();
  long progress_sum = 0;
  double wall = sweep.wall_seconds;  // the assembler's, plus every child's
  for (const auto& p : jobs::sweep_points(sweep)) {
    const std::string id = p.value("job", std::string());
    json child = {{"jobID", id}, {"point", p.value("name", "")}, {"label", p.value("label", "")},
                  {"href", base + "/jobs/" + id}};
    const auto it = by_id.find(id);
    if (it != by_id.end()) {
      const JobRecord& c = *it->second;
      const int progress = jobs::is_final(c.status) ? 100 : c.progress;
      child["status"] = jobs::to_string(c.status);
      child["progress"] = progress;
      counts[jobs::to_string(c.status)] = counts[jobs::to_string(c.status)].get<long>() + 1;
      progress_sum += progress;
      wall += c.wall_seconds;
    } else {
      child["status"] = "missing";  // removed by its owner
      progress_sum += 100;
    }
    listed.push_back(std::move(child));
  }
  const long n = static_cast<long>(listed.size());
  const long done = counts["successful"].get<long>() + counts["failed"].get<long>() +
                    counts["dismissed"].get<long>();
  s["wall_seconds"] = wall;
  s["sweep"] = {{"points", n}, {"counts", counts}, {"children", listed},
                {"summary", base + "/jobs/" + sweep.id + "/outputs/summary.csv"}};
  if (sweep.status == JobStatus::Accepted && n > 0) {
    const bool started = done > 0 || counts["running"].get<long>() > 0;
    if (started) s["status"] = "running";
    s["progress"] = std::min<long>(99, progress_sum / n);
    s["message"] = std::to_string(done) + " of " + std::to_string(n) + " points done (" +
                   std::to_string(counts["running"].get<long>()) + " running, " +
                   std::to_string(counts["accepted"].get<long>()) + " waiting)";
  } else if (sweep.status == JobStatus::Running) {  // the assembler has it
    s["progress"] = 99;
    s["message"] = sweep.message.empty() || sweep.message == "starting" ? "assembling the results"
                                                                        : sweep.message;
  }
  for (const auto& c : listed)
    s["links"].push_back(link_to(c["href"], "item", kJsonType, "point " + c["point"].get<std::string>()));
}

json sweep_results_document(const JobRecord& sweep, const std::vector<jobs::OutputEntry>& outputs,
                            const std::vector<JobRecord>& children, const std::string& base) {
  const std::string job_href = base + "/jobs/" + sweep.id;
  json r = json::object();
  for (const auto& e : outputs) {
    const json ref = {{"href", job_href + "/outputs/" + encode_path(e.name)}, {"type", e.media_type}};
    if (e.name == "summary.csv") r["summary"] = ref;
    if (e.name == "sheet.png") r["sheet"] = ref;
    if (e.name == "sweep.json") r["sweep"] = ref;
  }
  json status = json::object();
  add_sweep_status(status, sweep, children, base);
  r["children"] = status["sweep"]["children"];
  r["outputs"] = {{"href", job_href + "/outputs"}, {"type", kJsonType}};
  return r;
}

}  // namespace sphdrop::server
