#include "server/api_context.h"

#include "jobs/artifacts.h"
#include "server/http_util.h"
#include "server/sweep_documents.h"

namespace sphdrop::server {

std::string ApiContext::base(const httplib::Request& req) const {
  if (!opt.base_url.empty()) return opt.base_url;
  // The address this connection reached, never the client's Host header (issue 9, #10).
  std::string host = req.local_addr.empty() ? opt.host : req.local_addr;
  const int p = req.local_addr.empty() ? port : req.local_port;
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return "http://" + host + ":" + std::to_string(p);
}

Principal ApiContext::principal(const httplib::Request& req) const {
  if (!opt.tokens.enabled()) return {"anonymous", false};
  return opt.tokens.identify(req.get_header_value("Authorization")).value_or(Principal{"anonymous", false});
}

jobs::Viewer ApiContext::viewer(const httplib::Request& req) const {
  if (!opt.tokens.enabled()) return jobs::Viewer::all();
  const Principal p = principal(req);
  return jobs::Viewer::of(p.name, p.admin);
}

void ApiContext::no_such_job(httplib::Response& res, const std::string& id,
                             const httplib::Request& req) const {
  if (const auto gone = svc.tombstone(id, viewer(req)))
    return send_problem(res, 410, our_type("job-gone"), "Job gone",
                        "job " + gone->id + " was removed (" + gone->reason + ") at " +
                            jobs::format_time(gone->removed),
                        req.path, {{"jobID", gone->id}});
  send_problem(res, 404, ogc_type("no-such-job"), "No such job",
               "job " + loggable(id) + " does not exist", req.path);
}

std::optional<jobs::JobRecord> ApiContext::find_job(const httplib::Request& req,
                                                    httplib::Response& res) const {
  const std::string id = req.matches[1];
  std::optional<jobs::JobRecord> job = svc.get(id, viewer(req));
  if (!job) no_such_job(res, id, req);
  return job;
}

ServiceFacts ApiContext::facts() const {
  ServiceFacts f;
  f.limits = svc.limits();
  f.workers = workers.configured;
  f.workers_alive = workers.alive ? workers.alive() : 0;
  f.workers_busy = workers.busy ? workers.busy() : 0;
  f.threads_per_job = workers.threads_per_job;
  f.http_threads = opt.http_threads;
  f.auth_required = opt.tokens.enabled();
  f.max_json_depth = opt.max_json_depth;
  f.max_header_bytes = opt.max_header_bytes;
  f.max_header_fields = opt.max_header_fields;
  f.idle_timeout_seconds = opt.keep_alive_seconds;
  f.head_timeout_seconds = opt.head_timeout_seconds;
  f.request_timeout_seconds = opt.request_timeout_seconds;
  const auto c = svc.counts();
  f.queued = c.accepted;
  f.running = c.running;
  return f;
}

json ApiContext::status_of(const jobs::JobRecord& job, const std::string& b) const {
  json s = status_info(job, b);
  if (job.process_id == jobs::JobService::kSweepProcessId)
    add_sweep_status(s, job, svc.sweep_children(job), b);
  return s;
}

}  // namespace sphdrop::server
