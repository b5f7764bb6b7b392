// Route group: the job list, a job's status, dismiss, its results document and its outputs
// listing.
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/openapi.h"
#include "server/sweep_documents.h"

#include "jobs/job_log.h"

#include <chrono>
#include <sstream>
#include <thread>

namespace sphdrop::server {

namespace {

using httplib::Request;
using httplib::Response;
using jobs::JobStatus;
using Clock = std::chrono::steady_clock;

constexpr int kDefaultJobLimit = 10, kMaxJobLimit = 10000;  // OGC API - Processes job-list

/// `datetime`: an RFC 3339 instant (the second it names, when it has no fraction) or an
/// interval "start/end" with ".." or "" for an open end; it bounds `created`.
bool parse_datetime(const std::string& v, jobs::ListQuery& q) {
  const auto slash = v.find('/');
  if (slash == std::string::npos) {
    bool fraction = false;
    const auto t = parse_rfc3339(v, &fraction);
    if (!t) return false;
    q.created_after = *t;
    q.created_before = *t + (fraction ? 0 : 999);
    return true;
  }
  const std::string a = v.substr(0, slash), b = v.substr(slash + 1);
  auto open_end = [](const std::string& x) { return x.empty() || x == ".."; };
  if (open_end(a) && open_end(b)) return true;  // unbounded on both sides
  if (!open_end(a)) {
    const auto t = parse_rfc3339(a);
    if (!t) return false;
    q.created_after = *t;
  }
  if (!open_end(b)) {
    const auto t = parse_rfc3339(b);
    if (!t) return false;
    q.created_before = *t;
  }
  return !(q.created_after && q.created_before && *q.created_after > *q.created_before);
}

/// The filters of GET /jobs from the query string; problems name the parameter. `echo` gets
/// the filters for the self and next links.
jobs::ListQuery job_list_query(const Request& req, jobs::Viewer viewer,
                               std::vector<config::Problem>& problems, std::string& echo,
                               bool& empty_result) {
  jobs::ListQuery q(std::move(viewer));
  q.limit = kDefaultJobLimit;
  auto add_echo = [&](const char* name, const std::string& value) {
    echo += std::string("&") + name + "=" + encode_query(value);
  };
  if (req.has_param("limit")) {
    const auto v = parse_integer(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > kMaxJobLimit)
      problems.push_back({"limit", "must be an integer in [1, " + std::to_string(kMaxJobLimit) + "]"});
    else q.limit = static_cast<int>(*v);
  }
  if (req.has_param("cursor")) {
    const std::string c = req.get_param_value("cursor");
    const auto v = c.size() > 1 && c[0] == 's' ? parse_integer(c.substr(1)) : std::nullopt;
    if (!v) problems.push_back({"cursor", "not a cursor of this service"});
    else q.before_seq = *v;
  }
  std::string status_filter;
  for (size_t i = 0; i < req.get_param_value_count("status"); ++i) {
    std::stringstream ss(req.get_param_value("status", i));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) continue;
      const auto st = jobs::parse_status(item);
      if (!st) problems.push_back({"status", "unknown status '" + loggable(item) +
                                                 "' (accepted, running, successful, failed, dismissed)"});
      else q.statuses.push_back(*st);
      status_filter += (status_filter.empty() ? "" : ",") + item;
    }
  }
  if (!status_filter.empty()) add_echo("status", status_filter);
  if (req.has_param("processID")) {
    q.process_id = req.get_param_value("processID");
    if (*q.process_id != jobs::JobService::kProcessId) empty_result = true;
    add_echo("processID", *q.process_id);
  }
  if (req.has_param("type")) {
    if (req.get_param_value("type") != "process") empty_result = true;
    add_echo("type", req.get_param_value("type"));
  }
  if (req.has_param("datetime")) {
    const std::string v = req.get_param_value("datetime");
    if (!parse_datetime(v, q))
      problems.push_back({"datetime", "an RFC 3339 date-time or an interval start/end (open end: ..)"});
    add_echo("datetime", v);
  }
  for (const char* name : {"minDuration", "maxDuration"}) {
    if (!req.has_param(name)) continue;
    const auto v = parse_integer(req.get_param_value(name));
    if (!v) {
      problems.push_back({name, "must be a whole number of seconds"});
      continue;
    }
    (std::string(name) == "minDuration" ? q.min_duration_seconds : q.max_duration_seconds) =
        static_cast<double>(*v);
    add_echo(name, std::to_string(*v));
  }
  if (q.min_duration_seconds && q.max_duration_seconds &&
      *q.min_duration_seconds > *q.max_duration_seconds)
    problems.push_back({"minDuration", "is larger than maxDuration"});
  return q;
}

void list_jobs(ApiContext& ctx, const Request& req, Response& res) {
  std::vector<config::Problem> problems;
  std::string filters;
  bool empty_result = false;
  const jobs::ListQuery q = job_list_query(req, ctx.viewer(req), problems, filters, empty_result);
  if (!problems.empty()) {
    json errors = json::array();
    for (const auto& p : problems) errors.push_back({{"parameter", p.pointer}, {"detail", p.detail}});
    return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                        std::to_string(problems.size()) + " invalid query parameter(s)", req.path,
                        {{"errors", errors}});
  }
  const std::string b = ctx.base(req);
  jobs::ListPage page;
  if (!empty_result) page = ctx.svc.list(q);
  json list = json::array();
  for (const auto& j : page.jobs) list.push_back(ctx.status_of(j, b));
  const std::string self = b + "/jobs?limit=" + std::to_string(q.limit) + filters;
  json links = json::array({{{"href", self}, {"rel", "self"}, {"type", kJson}}});
  if (page.next_before)
    links.push_back({{"href", self + "&cursor=s" + std::to_string(*page.next_before)},
                     {"rel", "next"},
                     {"type", kJson}});
  send_json(res, 200, {{"jobs", list}, {"numberReturned", list.size()}, {"links", links}});
}

void job_status(ApiContext& ctx, const Request& req, Response& res) {
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  if (!jobs::is_final(job->status)) res.set_header("Retry-After", "2");  // polling hint
  json s = ctx.status_of(*job, ctx.base(req));
  if (job->status == JobStatus::Accepted)
    if (const auto position = ctx.svc.queue_position(job->id, ctx.viewer(req)))
      s["queue_position"] = *position;
  send_json(res, 200, s);
}

// Answers at once: a running job's worker stops at its next step, and its status says
// "cancelling" until then.
void dismiss(ApiContext& ctx, const Request& req, Response& res) {
  const std::string id = req.matches[1];
  const jobs::DismissResult r = ctx.svc.dismiss(id, ctx.viewer(req));
  switch (r.outcome) {
    case jobs::DismissResult::Outcome::Cancelled:
      return send_json(res, 200, ctx.status_of(*r.job, ctx.base(req)));
    case jobs::DismissResult::Outcome::Removed: {
      json s = ctx.status_of(*r.job, ctx.base(req));
      s["status"] = "dismissed";
      s["message"] = "removed with its outputs; /jobs/" + r.job->id + " answers 410 Gone from now on";
      s["links"] = json::array();
      return send_json(res, 200, s);
    }
    case jobs::DismissResult::Outcome::Busy:
      return send_problem(res, 409, our_type("job-busy"), "Job busy",
                          "job " + id + " has jobs that still run; cancel them first", req.path);
    case jobs::DismissResult::Outcome::Gone:
    case jobs::DismissResult::Outcome::NotFound: return ctx.no_such_job(res, id, req);
  }
}

void job_log(ApiContext& ctx, const Request& req, Response& res) {
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  std::size_t tail = 0;
  if (req.has_param("tail")) {
    const auto v = parse_integer(req.get_param_value("tail"));
    if (!v || *v < 1 || *v > 100000)
      return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                          "tail must be an integer in [1, 100000]", req.path);
    tail = static_cast<std::size_t>(*v);
  }
  res.status = 200;
  res.set_content(jobs::JobLog::tail(ctx.svc.artifacts().log_file(job->id), tail),
                  "text/plain; charset=utf-8");
}

void results(ApiContext& ctx, const Request& req, Response& res) {
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  switch (job->status) {
    case JobStatus::Accepted:
    case JobStatus::Running:
      return send_problem(res, 404, ogc_type("result-not-ready"), "Result not ready",
                          "job " + job->id + " is " + jobs::to_string(job->status) + " (" +
                              std::to_string(job->progress) + "%)",
                          req.path, {{"jobID", job->id}, {"progress", job->progress}});
    case JobStatus::Dismissed:
      return send_problem(res, 410, our_type("job-dismissed"), "Job dismissed",
                          "job " + job->id + " was dismissed; its outputs so far remain under " +
                              "/jobs/" + job->id + "/outputs",
                          req.path, {{"jobID", job->id}});
    case JobStatus::Failed: {
      const std::string kind = job->failure_kind.value_or("internal");
      const bool service_side = kind == "resource" || kind == "internal";
      const std::string type = "/problems/" + kind + "-failure";
      return send_problem(res, service_side ? 500 : 422, type, "Job failed (" + kind + ")",
                          job->failure_reason.value_or(job->message), req.path,
                          {{"jobID", job->id},
                           {"failure", {{"kind", kind},
                                        {"reason", job->failure_reason.value_or(job->message)}}}});
    }
    case JobStatus::Successful:
      if (job->process_id == jobs::JobService::kSweepProcessId)
        return send_json(res, 200, sweep_results_document(*job, ctx.svc.artifacts().list(job->id),
                                                          ctx.svc.sweep_children(*job), ctx.base(req)));
      return send_json(res, 200,
                       results_document(*job, ctx.svc.artifacts().list(job->id), ctx.base(req)));
  }
}

void outputs(ApiContext& ctx, const Request& req, Response& res) {
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  const std::string kind = req.has_param("kind") ? req.get_param_value("kind") : "";
  size_t limit = 1000;
  if (req.has_param("limit")) {
    const auto v = parse_integer(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > 10000)
      return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                          "limit must be an integer in [1, 10000]", req.path);
    limit = static_cast<size_t>(*v);
  }
  const std::string after = req.has_param("cursor") ? req.get_param_value("cursor") : "";
  const std::string b = ctx.base(req), href = b + "/jobs/" + job->id;
  json list = json::array();
  std::string last;
  bool more = false;
  for (const auto& e : ctx.svc.artifacts().list(job->id)) {
    if (!kind.empty() && e.kind != kind) continue;
    if (!after.empty() && e.name <= after) continue;
    if (list.size() == limit) {
      more = true;
      break;
    }
    list.push_back(output_entry(e, href));
    last = e.name;
  }
  std::string q = "?limit=" + std::to_string(limit) + (kind.empty() ? "" : "&kind=" + encode_query(kind));
  json links = json::array({{{"href", href + "/outputs" + q}, {"rel", "self"}, {"type", kJson}},
                            {{"href", href}, {"rel", "up"}, {"type", kJson}}});
  if (more)
    links.push_back({{"href", href + "/outputs" + q + "&cursor=" + encode_query(last)},
                     {"rel", "next"}, {"type", kJson}});
  send_json(res, 200, {{"jobID", job->id}, {"status", jobs::to_string(job->status)},
                       {"outputs", list}, {"links", links}});
}

}  // namespace

void add_job_routes(ApiContext& ctx) {
  RouteTable& t = ctx.routes;
  const json string = {{"type", "string"}};
  t.add(Route::get("/jobs", "getJobs", "Jobs, newest first, cursor paging")
            .parameter(oas::query_parameter("limit", {{"type", "integer"},
                                                      {"minimum", 1},
                                                      {"maximum", kMaxJobLimit},
                                                      {"default", kDefaultJobLimit}}))
            .parameter(oas::query_parameter("cursor", string, "opaque; from links[rel=next]"))
            .parameter({{"name", "status"}, {"in", "query"},
                        {"schema", {{"type", "array"},
                                    {"items", {{"type", "string"},
                                               {"enum", {"accepted", "running", "successful",
                                                         "failed", "dismissed"}}}}}},
                        {"style", "form"}, {"explode", false}})
            .parameter(oas::query_parameter("processID", string))
            .parameter(oas::query_parameter("type", string))
            .parameter(oas::query_parameter(
                "datetime", string,
                "RFC 3339 date-time or interval start/end (.. for an open end); bounds `created`"))
            .parameter(oas::query_parameter("minDuration", {{"type", "integer"}, {"minimum", 0}},
                                            "seconds run at least (started to finished or now)"))
            .parameter(oas::query_parameter("maxDuration", {{"type", "integer"}, {"minimum", 0}},
                                            "seconds run at most"))
            .response("200", oas::json_response("job list", oas::ref("jobList")))
            .response("400", oas::problem("bad parameter"))
            .handled_by(with_context(ctx, &list_jobs)));
  t.add(Route::get("/jobs/{jobID}", "getStatus", "Job status")
            .parameter(oas::job_id_parameter())
            .response("200", oas::json_response("statusInfo", oas::ref("statusInfo")))
            .response("404", oas::problem("no-such-job"))
            .response("410", oas::problem("the job was removed"))
            .handled_by(with_context(ctx, &job_status)));
  t.add(Route::del("/jobs/{jobID}", "dismiss",
                   "Dismiss: cancels an accepted or running job (record kept); removes a finished "
                   "or dismissed one with its outputs (then 410 Gone)")
            .parameter(oas::job_id_parameter())
            .response("200", oas::json_response("statusInfo", oas::ref("statusInfo")))
            .response("404", oas::problem("no-such-job"))
            .response("409", oas::problem("jobs of this one still run"))
            .response("410", oas::problem("the job was removed"))
            .handled_by(with_context(ctx, &dismiss)));
  t.add(Route::get("/jobs/{jobID}/log", "getLog", "The job's log: attempts, progress, warnings, its end")
            .parameter(oas::job_id_parameter())
            .parameter(oas::query_parameter("tail", {{"type", "integer"}, {"minimum", 1}, {"maximum", 100000}},
                                            "only the last lines"))
            .response("200", {{"description", "plain text, one event per line"},
                              {"content", {{"text/plain", {{"schema", {{"type", "string"}}}}}}}})
            .response("400", oas::problem("bad parameter"))
            .response("404", oas::problem("no-such-job"))
            .response("410", oas::problem("the job was removed"))
            .handled_by(with_context(ctx, &job_log)));
  t.add(Route::get("/jobs/{jobID}/results", "getResult", "Links to the results of a successful job")
            .parameter(oas::job_id_parameter())
            .response("200", oas::json_response("results", {{"type", "object"}}))
            .response("404", oas::problem("no-such-job or result-not-ready"))
            .response("410", oas::problem("the job was dismissed or removed"))
            .response("422", oas::problem("the job failed (input, numerical, timeout)"))
            .response("500", oas::problem("the job failed (resource, internal)"))
            .handled_by(with_context(ctx, &results)));
  t.add(Route::get("/jobs/{jobID}/outputs", "getOutputs", "Output files, in any state")
            .parameter(oas::job_id_parameter())
            .parameter(oas::query_parameter("kind", string))
            .parameter(oas::query_parameter("limit", {{"type", "integer"}}))
            .parameter(oas::query_parameter("cursor", string))
            .response("200", oas::json_response("listing", oas::ref("outputList")))
            .response("404", oas::problem("no-such-job"))
            .response("410", oas::problem("the job was removed"))
            .handled_by(with_context(ctx, &outputs)));
}

}  // namespace sphdrop::server
