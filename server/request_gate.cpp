#include "server/request_gate.h"

#include "server/http_util.h"

namespace sphdrop::server {

namespace {

using httplib::Request;
using httplib::Response;
using Handled = httplib::Server::HandlerResponse;

bool is_download_path(const std::string& path) {
  return path.rfind("/jobs/", 0) == 0 && path.find("/outputs/") != std::string::npos;
}

/// Answers a request whose body must not be read; the unread body is still on the wire, so the
/// connection is closed after the answer.
Handled refuse(const Request& req, Response& res, int status, const char* type, const char* title,
               const std::string& detail) {
  ranges_of(req).clear();
  send_problem(res, status, our_type(type), title, detail, req.path);
  res.set_header("Connection", "close");
  return Handled::Handled;
}

bool needs_token(const ApiContext& ctx, const Request& req) {
  if (!ctx.opt.tokens.enabled()) return false;
  const Route* route = ctx.routes.find(req.method, req.path);
  return !(route && route->open);
}

Handled refuse_unauthenticated(const Request& req, Response& res) {
  const std::string auth = req.get_header_value("Authorization");
  ranges_of(req).clear();
  send_problem(res, 401, our_type("unauthorized"), "Unauthorized",
               auth.empty() ? "this service needs Authorization: Bearer <token>"
                            : "the bearer token is not valid",
               req.path);
  res.set_header("WWW-Authenticate", auth.empty() ? "Bearer realm=\"sphdrop\""
                                                  : "Bearer realm=\"sphdrop\", error=\"invalid_token\"");
  if (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0")
    res.set_header("Connection", "close");
  return Handled::Handled;
}

}  // namespace

Handled gate_request(const ApiContext& ctx, const Request& req, Response& res) {
  if (req.has_header("Transfer-Encoding"))
    return refuse(req, res, 411, "length-required", "Length required",
                  "chunked request bodies are not accepted; send the body with Content-Length");
  if (req.has_header("Content-Encoding"))
    return refuse(req, res, 415, "unsupported-content-encoding", "Unsupported media type",
                  "compressed request bodies (Content-Encoding) are not accepted");
  const bool sends_body = req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
  if (sends_body && !req.has_header("Content-Length"))
    return refuse(req, res, 411, "length-required", "Length required",
                  "a " + req.method + " request needs Content-Length (0 for no body)");
  if (req.has_header("Content-Length")) {
    const auto n = parse_integer(trim(req.get_header_value("Content-Length")));
    const auto limit = ctx.svc.limits().max_body_bytes;
    if (!n) return refuse(req, res, 400, "bad-request", "Bad request", "invalid Content-Length");
    if (static_cast<unsigned long long>(*n) > limit)
      return refuse(req, res, 413, "payload-too-large", "Payload too large",
                    "the request body has " + std::to_string(*n) + " bytes; the limit is " +
                        std::to_string(limit));
  }
  if (needs_token(ctx, req) && !ctx.opt.tokens.authenticate(req.get_header_value("Authorization")))
    return refuse_unauthenticated(req, res);
  if (!req.ranges.empty() && !is_download_path(req.path)) ranges_of(req).clear();
  return Handled::Unhandled;
}

}  // namespace sphdrop::server
