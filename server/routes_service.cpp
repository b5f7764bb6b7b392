// Route group: the service's own resources: /health (open), /service-info, /openapi.json.
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/openapi.h"

namespace sphdrop::server {

namespace {

using httplib::Request;
using httplib::Response;

void health(ApiContext& ctx, const Request&, Response& res) {
  json h = {{"status", "ok"}};
  bool ok = true;
  try {
    const auto c = ctx.svc.counts();
    h["jobs"] = {{"accepted", c.accepted}, {"running", c.running}};
  } catch (const std::exception&) {
    ok = false;
    h["store"] = "unavailable";
  }
  const WorkerFacts& w = ctx.workers;
  const int alive = w.alive ? w.alive() : 0;
  h["workers"] = {{"configured", w.configured}, {"alive", alive}, {"busy", w.busy ? w.busy() : 0}};
  if (alive < w.configured) ok = false;
  if (!ok) {
    h["status"] = "unavailable";
    res.set_header("Retry-After", "5");
  }
  send_json(res, ok ? 200 : 503, h);
}

void info(ApiContext& ctx, const Request& req, Response& res) {
  send_json(res, 200, service_info(ctx.base(req), ctx.facts()));
}

/// The service's own families (jobs, queue, workers, step rate, connections).
std::string service_metrics(ApiContext& ctx) {
  using prom::family;
  using prom::number;
  std::string out;
  auto sample = [&](const std::string& name, const std::string& labels, double v) {
    out += name + (labels.empty() ? "" : "{" + labels + "}") + " " + number(v) + "\n";
  };
  const jobs::JobCounts c = ctx.svc.count(jobs::CountQuery{});
  out += family("sphdrop_jobs", "gauge", "Jobs in the store by status.");
  for (auto st : {jobs::JobStatus::Accepted, jobs::JobStatus::Running, jobs::JobStatus::Successful,
                  jobs::JobStatus::Failed, jobs::JobStatus::Dismissed})
    sample("sphdrop_jobs", std::string("status=\"") + jobs::to_string(st) + "\"",
           static_cast<double>(c.of(st)));
  out += family("sphdrop_queue_depth", "gauge", "Accepted jobs waiting for a worker.");
  sample("sphdrop_queue_depth", "", static_cast<double>(c.accepted));

  jobs::ListQuery running(jobs::Viewer::all());  // the service's totals, whoever asks
  running.statuses = {jobs::JobStatus::Running};
  running.limit = 1000;
  double steps_per_second = 0;
  for (const auto& j : ctx.svc.list(running).jobs)
    if (j.sim.is_object() && j.sim.value("steps_per_second", json()).is_number())
      steps_per_second += j.sim["steps_per_second"].get<double>();
  out += family("sphdrop_steps_per_second", "gauge",
                "Simulation time steps per wall second, summed over the running jobs.");
  sample("sphdrop_steps_per_second", "", steps_per_second);

  const WorkerFacts& w = ctx.workers;
  out += family("sphdrop_workers", "gauge", "Worker threads of this node by state.");
  sample("sphdrop_workers", "state=\"configured\"", w.configured);
  sample("sphdrop_workers", "state=\"alive\"", w.alive ? w.alive() : 0);
  sample("sphdrop_workers", "state=\"busy\"", w.busy ? w.busy() : 0);

  if (const ConnectionCounters* k = ctx.connections) {
    out += family("sphdrop_http_connections_open", "gauge", "Client connections being served.");
    sample("sphdrop_http_connections_open", "", static_cast<double>(k->open.load()));
    out += family("sphdrop_http_connections_total", "counter", "Client connections accepted.");
    sample("sphdrop_http_connections_total", "", static_cast<double>(k->accepted.load()));
    out += family("sphdrop_http_connections_refused_total", "counter",
                  "Connections ended by the server before a response, by reason.");
    sample("sphdrop_http_connections_refused_total", "reason=\"busy\"",
           static_cast<double>(k->refused_busy.load()));
    sample("sphdrop_http_connections_refused_total", "reason=\"head_timeout\"",
           static_cast<double>(k->head_timeouts.load()));
    sample("sphdrop_http_connections_refused_total", "reason=\"head_too_large\"",
           static_cast<double>(k->head_too_large.load()));
    sample("sphdrop_http_connections_refused_total", "reason=\"body_timeout\"",
           static_cast<double>(k->body_timeouts.load()));
    out += family("sphdrop_http_connections_idle_closed_total", "counter",
                  "Connections closed after the idle timeout without a request.");
    sample("sphdrop_http_connections_idle_closed_total", "", static_cast<double>(k->idle_closed.load()));
  }
  return out;
}

void metrics(ApiContext& ctx, const Request&, Response& res) {
  std::string text = service_metrics(ctx);
  ctx.metrics.write(text);
  res.status = 200;
  res.set_content(text, "text/plain; version=0.0.4; charset=utf-8");
}

void openapi_document(ApiContext& ctx, const Request& req, Response& res) {
  res.status = 200;
  res.set_content(to_text(openapi(ctx.base(req), ctx.opt.tokens.enabled(), ctx.routes)),
                  kOpenApiMediaType);
}

}  // namespace

void add_service_routes(ApiContext& ctx) {
  RouteTable& t = ctx.routes;
  const json object = {{"type", "object"}};
  t.add(Route::get("/health", "getHealth", "Liveness (no authentication)")
            .without_auth()
            .response("200", oas::json_response("ok", object))
            .response("503", oas::json_response("worker pool or store down", object))
            .handled_by(with_context(ctx, &health)));
  t.add(Route::get("/service-info", "getServiceInfo", "Versions, limits, queue, status mapping")
            .response("200", oas::json_response("service info", object))
            .handled_by(with_context(ctx, &info)));
  t.add(Route::get("/metrics", "getMetrics", "Prometheus metrics (text exposition format 0.0.4)")
            .response("200", {{"description", "metrics"},
                              {"content", {{"text/plain", {{"schema", {{"type", "string"}}}}}}}})
            .handled_by(with_context(ctx, &metrics)));
  t.add(Route::get("/openapi.json", "getOpenApi", "This document")
            .response("200", {{"description", "OpenAPI 3.0"}})
            .handled_by(with_context(ctx, &openapi_document)));
}

}  // namespace sphdrop::server
