// The one table of the API's routes: each entry is registered with cpp-httplib and is the
// operation of that path in /openapi.json, so the two cannot disagree (tests/server check it).
//
// A path is written as in OpenAPI ("/jobs/{jobID}"); a parameter matches one path segment
// unless it names its own pattern, "{name:.+}" (the pattern is used for routing only, the
// document shows "{name}"). Handlers read path parameters positionally from req.matches[1...].
//
// Adding a route: add one Route in the route group it belongs to (server/routes_*.cpp, or a new
// group declared in server/api_context.h) with its OpenAPI description; nothing else registers
// handlers with httplib.
#pragma once

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <regex>
#include <string>
#include <vector>

namespace sphdrop::server {

using nlohmann::json;

using RouteHandler = std::function<void(const httplib::Request&, httplib::Response&)>;

struct Route {
  std::string method;        // GET, POST, PUT, PATCH, DELETE
  std::string path;          // OpenAPI path template, optionally "{name:regex}"
  std::string operation_id;  // OpenAPI operationId, unique in the table
  std::string summary;
  json parameters = json::array();  // OpenAPI Parameter Objects (path ones included)
  json request_body;                // OpenAPI Request Body Object; null: the route takes none
  json responses;                   // OpenAPI Responses Object: {"200": {...}, "404": {...}}
  bool open = false;                // served without authentication (documented security: [])
  RouteHandler handler;
  /// Optional HTML page of the same resource, served instead of `handler` when the request asks
  /// for text/html (`?f=html`, or an Accept header preferring it; `?f=json` forces JSON).
  RouteHandler html;

  // Builders, so that a route reads as one statement:
  //   Route::get("/jobs/{jobID}", "getStatus", "Job status")
  //       .parameter(oas::job_id_parameter())
  //       .response("200", oas::json_response("statusInfo", oas::ref("statusInfo")))
  //       .handled_by([&ctx](const Request& req, Response& res) { ... })
  static Route make(std::string method, std::string path, std::string operation_id,
                    std::string summary);
  static Route get(std::string path, std::string operation_id, std::string summary) {
    return make("GET", std::move(path), std::move(operation_id), std::move(summary));
  }
  static Route post(std::string path, std::string operation_id, std::string summary) {
    return make("POST", std::move(path), std::move(operation_id), std::move(summary));
  }
  static Route del(std::string path, std::string operation_id, std::string summary) {
    return make("DELETE", std::move(path), std::move(operation_id), std::move(summary));
  }
  Route& parameter(json p) {
    parameters.push_back(std::move(p));
    return *this;
  }
  Route& body(json b) {
    request_body = std::move(b);
    return *this;
  }
  Route& response(const std::string& status, json r) {
    responses[status] = std::move(r);
    return *this;
  }
  Route& without_auth() {
    open = true;
    return *this;
  }
  Route& handled_by(RouteHandler h) {
    handler = std::move(h);
    return *this;
  }
};

/// Content negotiation between a resource's JSON and its HTML page (pygeoapi's convention):
/// `f=html` / `f=json` decide; otherwise HTML when the Accept header lists text/html before
/// any JSON type (browsers), JSON for everything else (API clients, `*/*`).
bool wants_html(const httplib::Request& req);

class RouteTable {
 public:
  /// Adds a route; throws std::logic_error on a duplicate method + path or operationId, an
  /// unknown method or a malformed path template.
  void add(Route route);
  const std::vector<Route>& routes() const { return routes_; }

  /// Gives the route with this operationId an HTML page (throws std::logic_error if unknown).
  void attach_html(const std::string& operation_id, RouteHandler page);

  /// Registers every route's handler with the server (call once, after the last add(), before
  /// listening; add() refuses routes afterwards).
  void install(httplib::Server& server) const;

  /// The route whose method and path template match a request path; nullptr when none.
  const Route* find(const std::string& method, const std::string& path) const;
  /// Methods that some route serves at this request path (for 405 and Allow), sorted.
  std::vector<std::string> methods_at(const std::string& path) const;

  /// The route whose handler runs (or ran last) on this thread; nullptr after clear_current().
  static const Route* current();
  static void clear_current();

  /// The OpenAPI "paths" object of the whole table.
  json openapi_paths() const;

  /// "/jobs/{jobID}/outputs/{name:.+}" -> "/jobs/{jobID}/outputs/{name}".
  static std::string document_path(const std::string& path_template);
  /// "/jobs/{jobID}/outputs/{name:.+}" -> "/jobs/([^/]+)/outputs/(.+)" (httplib's regex).
  static std::string routing_pattern(const std::string& path_template);

 private:
  std::vector<Route> routes_;
  std::vector<std::regex> matchers_;  // routing_pattern() of routes_[i], compiled once
  mutable bool installed_ = false;    // handlers hold pointers into routes_ from then on
};

}  // namespace sphdrop::server
