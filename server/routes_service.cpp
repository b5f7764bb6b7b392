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
  if (!ok) h["status"] = "unavailable";
  send_json(res, ok ? 200 : 503, h);
}

void info(ApiContext& ctx, const Request& req, Response& res) {
  send_json(res, 200, service_info(ctx.base(req), ctx.facts()));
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
  t.add(Route::get("/openapi.json", "getOpenApi", "This document")
            .response("200", {{"description", "OpenAPI 3.0"}})
            .handled_by(with_context(ctx, &openapi_document)));
}

}  // namespace sphdrop::server
