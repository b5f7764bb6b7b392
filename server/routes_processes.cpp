// Route group: the landing page, conformance, the process list and description, and job
// submission (POST /processes/{processID}/execution).
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/input_schema.h"
#include "server/json_body.h"
#include "server/openapi.h"
#include "server/sweep_documents.h"

#include <stdexcept>

namespace sphdrop::server {

namespace {

using httplib::Request;
using httplib::Response;

bool is_sweep(const Request& req) { return std::string(req.matches[1]) == jobs::JobService::kSweepProcessId; }

bool is_our_process(const Request& req, Response& res) {
  if (std::string(req.matches[1]) == jobs::JobService::kProcessId || is_sweep(req)) return true;
  send_problem(res, 404, ogc_type("no-such-process"), "No such process",
               "process " + loggable(req.matches[1]) + " does not exist", req.path);
  return false;
}

/// The execute request's `outputs`: {outputID: {"transmissionMode": "reference"}} for outputs
/// the process declares. Every output is a file sent by reference (an href), so "value" is
/// refused rather than ignored.
void check_outputs(const json& outputs, const json& declared, jobs::SubmitRequest& sr) {
  if (!outputs.is_object()) {
    sr.envelope_problems.push_back({"/outputs", "must be an object {outputID: {\"transmissionMode\": \"reference\"}}"});
    return;
  }
  for (auto it = outputs.begin(); it != outputs.end(); ++it) {
    const std::string at = "/outputs/" + pointer_token(it.key());
    if (!declared.contains(it.key())) {
      std::string ids;
      for (auto d = declared.begin(); d != declared.end(); ++d) ids += (ids.empty() ? "" : ", ") + d.key();
      sr.envelope_problems.push_back({at, "not an output of this process (" + ids + ")"});
      continue;
    }
    if (!it->is_object()) {
      sr.envelope_problems.push_back({at, "must be an object"});
      continue;
    }
    for (auto m = it->begin(); m != it->end(); ++m) {
      if (m.key() == "transmissionMode") {
        if (!(m->is_string() && m->get<std::string>() == "reference"))
          sr.envelope_problems.push_back({at + "/transmissionMode",
                                          "only \"reference\": every output is a file, linked by href"});
      } else if (m.key() != "format") {
        sr.envelope_problems.push_back({at + "/" + pointer_token(m.key()), "unknown member"});
      }
    }
  }
}

/// Members of the execute request other than inputs and tags: checked, never ignored silently.
void check_envelope(const json& body, const json& declared_outputs, const CallbackPolicy& callbacks,
                    jobs::SubmitRequest& sr) {
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string& k = it.key();
    if (k == "inputs" || k == "tags") continue;
    if (k == "outputs") {
      check_outputs(*it, declared_outputs, sr);
      continue;
    }
    if (k == "response") {
      if (!(it->is_string() && it->get<std::string>() == "document"))
        sr.envelope_problems.push_back({"/response", "only \"document\" is supported"});
    } else if (k == "subscriber") {
      const auto problems = check_subscriber(*it, callbacks);
      for (const auto& [pointer, detail] : problems) sr.envelope_problems.push_back({pointer, detail});
      if (problems.empty()) sr.extra["subscriber"] = *it;  // stored with the job's request
    } else {
      sr.envelope_problems.push_back({"/" + pointer_token(k), "unknown member"});
    }
  }
}

void submit(ApiContext& ctx, const Request& req, Response& res) {
  if (!is_our_process(req, res)) return;
  const std::string ctype = lower(trim(req.get_header_value("Content-Type")));
  if (ctype.substr(0, ctype.find(';')) != "application/json")
    return send_problem(res, 415, our_type("unsupported-media-type"), "Unsupported media type",
                        "the body must be application/json, got '" +
                            loggable(req.get_header_value("Content-Type")) + "'",
                        req.path);
  json body;
  JsonBodyError bad;
  if (!parse_json_body(req.body, ctx.opt.max_json_depth, body, bad))
    return send_problem(res, 400, our_type(bad.too_deep ? "json-too-deep" : "invalid-json"),
                        bad.too_deep ? "JSON nested too deeply" : "Invalid JSON", bad.detail,
                        req.path,
                        {{"errors", json::array({{{"pointer", bad.pointer},
                                                  {"detail", bad.pointer_detail}}})}});
  if (!body.is_object())
    return send_problem(res, 400, our_type("invalid-input"), "Invalid input",
                        "the body must be an object {\"inputs\": <run configuration>}", req.path,
                        {{"errors", json::array({{{"pointer", ""}, {"detail", "must be an object"}}})}});
  jobs::SubmitRequest sr;
  const json declared = is_sweep(req) ? sweep_process_description("", json::object())["outputs"]
                                      : process_description("")["outputs"];
  check_envelope(body, declared, ctx.opt.callbacks, sr);
  if (req.has_header("Idempotency-Key")) {
    const std::string key = req.get_header_value("Idempotency-Key");
    bool ok = !key.empty() && key.size() <= 255;
    for (unsigned char c : key)
      if (c < 0x21 || c > 0x7e) ok = false;
    if (!ok)
      return send_problem(res, 400, our_type("invalid-idempotency-key"), "Invalid Idempotency-Key",
                          "the key must be 1 to 255 visible ASCII characters", req.path);
    sr.idempotency_key = key;
  }
  // the request document is moved into the submission, never copied
  if (auto in = body.find("inputs"); in != body.end()) sr.inputs = std::move(*in);
  if (auto tags = body.find("tags"); tags != body.end()) sr.tags = std::move(*tags);
  const Principal who = ctx.principal(req);
  sr.principal = who.name;
  sr.admin = who.admin || !ctx.opt.tokens.enabled();

  const jobs::SubmitResponse out = is_sweep(req) ? ctx.svc.submit_sweep(sr) : ctx.svc.submit(sr);
  const jobs::Limits& limits = ctx.svc.limits();
  switch (out.kind) {
    case jobs::SubmitResponse::Kind::Created:
    case jobs::SubmitResponse::Kind::Replayed: {
      const std::string b = ctx.base(req);
      res.set_header("Location", b + "/jobs/" + out.job->id);
      if (lower(req.get_header_value("Prefer")).find("respond-async") != std::string::npos)
        res.set_header("Preference-Applied", "respond-async");
      if (out.kind == jobs::SubmitResponse::Kind::Replayed)
        res.set_header("Idempotency-Replayed", "true");
      else if (ctx.callbacks && sr.extra.contains("subscriber"))
        ctx.callbacks->track(out.job->id, sr.extra["subscriber"]);
      return send_json(res, 201, ctx.status_of(*out.job, b));
    }
    case jobs::SubmitResponse::Kind::KeyConflict:
      return send_problem(res, 422, our_type("idempotency-key-reuse"), "Idempotency-Key reused",
                          "this Idempotency-Key was used with a different request body", req.path);
    case jobs::SubmitResponse::Kind::QueueFull:
      res.set_header("Retry-After", std::to_string(limits.retry_after_seconds));
      return send_problem(res, 503, our_type("queue-full"), "Queue full",
                          "the queue holds " + std::to_string(limits.max_queued) +
                              " accepted jobs, the limit; retry later",
                          req.path);
    case jobs::SubmitResponse::Kind::QuotaExceeded:
      res.set_header("Retry-After", std::to_string(limits.retry_after_seconds));
      return send_problem(res, 429, our_type("quota-exceeded"), "Quota exceeded",
                          out.problems.empty() ? "a quota of this principal is used up" : out.problems[0].detail,
                          req.path);
    case jobs::SubmitResponse::Kind::InsufficientStorage:
      res.set_header("Retry-After", std::to_string(limits.retry_after_seconds));
      return send_problem(res, 507, our_type("insufficient-storage"), "Insufficient storage",
                          out.problems.empty() ? "the service's disk is full" : out.problems[0].detail,
                          req.path);
    case jobs::SubmitResponse::Kind::Prepared:  // never asked for here
    case jobs::SubmitResponse::Kind::Invalid:
      return send_problem(res, 400, our_type("invalid-input"), "Invalid input",
                          std::to_string(out.problems.size()) + " problem(s) in the request",
                          req.path, {{"errors", pointer_errors(out.problems)}});
  }
  throw std::logic_error("submit: unexpected outcome");
}

void list_processes(ApiContext& ctx, const Request& req, Response& res) {
  std::size_t limit = 10;
  if (req.has_param("limit")) {
    const auto v = parse_integer(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > 10000)
      return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                          "limit must be an integer in [1, 10000]", req.path,
                          {{"errors", json::array({{{"parameter", "limit"},
                                                    {"detail", "must be an integer in [1, 10000]"}}})}});
    limit = static_cast<std::size_t>(*v);
  }
  json doc = process_list(ctx.base(req));
  json& list = doc["processes"];
  if (list.size() > limit) list.erase(list.begin() + static_cast<std::ptrdiff_t>(limit), list.end());
  send_json(res, 200, doc);
}

/// A GET route answering 200 with a document built from the links' base URL.
Route document_route(ApiContext& ctx, const char* path, const char* operation_id,
                     const char* summary, const char* description, json (*make)(const std::string&)) {
  return Route::get(path, operation_id, summary)
      .response("200", oas::json_response(description, {{"type", "object"}}))
      .handled_by([&ctx, make](const Request& req, Response& res) {
        send_json(res, 200, make(ctx.base(req)));
      });
}

}  // namespace

void add_process_routes(ApiContext& ctx) {
  RouteTable& t = ctx.routes;
  t.add(document_route(ctx, "/", "getLandingPage", "Landing page", "links", &landing_page));
  t.add(Route::get("/conformance", "getConformanceClasses", "Conformance classes")
            .response("200", oas::json_response("conformance", {{"type", "object"}}))
            .handled_by([](const Request&, Response& res) { send_json(res, 200, conformance()); }));
  t.add(Route::get("/processes", "getProcesses", "Process list")
            .parameter(oas::query_parameter(
                "limit", {{"type", "integer"}, {"minimum", 1}, {"maximum", 10000}, {"default", 10}}))
            .response("200", oas::json_response("processes", {{"type", "object"}}))
            .response("400", oas::problem("bad parameter"))
            .handled_by(with_context(ctx, &list_processes)));
  t.add(Route::get("/processes/{processID}", "getProcessDescription",
                   "Process description; inputs are the run-configuration schema")
            .parameter(oas::process_id_parameter())
            .response("200", oas::json_response("description", {{"type", "object"}}))
            .response("404", oas::problem("no-such-process"))
            .handled_by([&ctx](const Request& req, Response& res) {
              if (!is_our_process(req, res)) return;
              if (is_sweep(req))
                return send_json(res, 200, sweep_process_description(ctx.base(req), service_input_schema_oas30()));
              send_json(res, 200, process_description(ctx.base(req)));
            }));
  t.add(Route::post("/processes/{processID}/execution", "execute",
                    "Submit a job (always asynchronous)")
            .parameter(oas::process_id_parameter())
            .parameter({{"name", "Prefer"}, {"in", "header"}, {"schema", {{"type", "string"}}},
                        {"description", "respond-async (the only mode; echoed in Preference-Applied)"}})
            .parameter({{"name", "Idempotency-Key"}, {"in", "header"},
                        {"schema", {{"type", "string"}, {"maxLength", 255}}}})
            .body({{"required", true}, {"content", {{kJson, {{"schema", oas::ref("execute")}}}}}})
            .response("201", {{"description", "job accepted; Location: /jobs/{jobID}"},
                              {"headers", {{"Location", {{"schema", {{"type", "string"}}}}}}},
                              {"content", {{kJson, {{"schema", oas::ref("statusInfo")}}}}}})
            .response("400", oas::problem("invalid input: every problem in `errors` with a JSON "
                                          "pointer (also: not JSON, or nested too deeply)"))
            .response("401", oas::problem("missing or invalid bearer token"))
            .response("404", oas::problem("no-such-process"))
            .response("411", oas::problem("chunked request body"))
            .response("413", oas::problem("request body larger than the limit"))
            .response("415", oas::problem("not application/json, or a Content-Encoding"))
            .response("422", oas::problem("Idempotency-Key reused with a different body"))
            .response("503", oas::problem("queue full; see Retry-After"))
            .handled_by([&ctx](const Request& req, Response& res) { submit(ctx, req, res); }));
}

}  // namespace sphdrop::server
