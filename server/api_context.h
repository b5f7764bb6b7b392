// What every route group works with: the job service, the server's options and worker facts,
// the route table (for /openapi.json), and the lookups handlers share (links' base URL, the
// requesting principal, a job named in the path).
#pragma once

#include "jobs/job_service.h"
#include "server/documents.h"
#include "server/guarded_server.h"
#include "server/http_server.h"
#include "server/metrics.h"
#include "server/route_table.h"

#include <httplib.h>

#include <atomic>
#include <optional>
#include <string>

namespace sphdrop::server {

struct ApiContext {
  jobs::JobService& svc;
  ServerOptions opt;
  WorkerFacts workers;
  RouteTable routes;
  HttpMetrics metrics;
  const ConnectionCounters* connections = nullptr;  // of the server, once it exists
  int port = -1;  // the bound port, once bind() ran
  std::atomic<int> archives_in_flight{0};  // outputs.zip builds running now
  CallbackNotifier* callbacks = nullptr;    // follows jobs submitted with a subscriber

  ApiContext(jobs::JobService& s, ServerOptions o, WorkerFacts w)
      : svc(s), opt(std::move(o)), workers(std::move(w)) {}

  /// "scheme://host:port" that links in documents start with: --base-url, else the address
  /// the request's connection reached (the Host header is never used).
  std::string base(const httplib::Request& req) const;
  /// The token's principal, or "anonymous" without authentication.
  Principal principal(const httplib::Request& req) const;
  /// Whose jobs the request may see: the token's principal's (all of them for an admin token);
  /// without authentication the service has one user, who sees every job.
  jobs::Viewer viewer(const httplib::Request& req) const;
  /// The job of path parameter 1 as the request's viewer sees it, or nothing after answering
  /// 404 no-such-job (also for another principal's job) or 410 job-gone (removed).
  std::optional<jobs::JobRecord> find_job(const httplib::Request& req, httplib::Response& res) const;
  /// 410 when the viewer's job `id` was removed, 404 otherwise.
  void no_such_job(httplib::Response& res, const std::string& id, const httplib::Request& req) const;
  ServiceFacts facts() const;
  /// The job's statusInfo; a sweep's aggregated from its children (server/sweep_documents.h).
  json status_of(const jobs::JobRecord& job, const std::string& base) const;
};

/// A route handler that calls `f` with the context.
inline RouteHandler with_context(ApiContext& ctx,
                                 void (*f)(ApiContext&, const httplib::Request&, httplib::Response&)) {
  return [&ctx, f](const httplib::Request& req, httplib::Response& res) { f(ctx, req, res); };
}

// The route groups; each adds its routes (handlers and OpenAPI descriptions) to ctx.routes.
void add_process_routes(ApiContext& ctx);   // landing page, conformance, processes, execution
void add_job_routes(ApiContext& ctx);       // job list, status, dismiss, results, outputs
void add_download_routes(ApiContext& ctx);  // /jobs/{jobID}/outputs/{name}
void add_archive_routes(ApiContext& ctx);   // /jobs/{jobID}/outputs.zip
void add_page_routes(ApiContext& ctx);      // HTML pages of the above, /static/*, /presets (last)
void add_service_routes(ApiContext& ctx);   // health, service-info, openapi.json

}  // namespace sphdrop::server
