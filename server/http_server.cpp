#include "server/http_server.h"

#include "jobs/log.h"
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/guarded_server.h"
#include "server/request_gate.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace sphdrop::server {

namespace {

using httplib::Request;
using httplib::Response;
using Handled = httplib::Server::HandlerResponse;
using Clock = std::chrono::steady_clock;

// Start of the request being served on this thread (set by the pre-routing gate), for the log.
thread_local Clock::time_point t_start;
thread_local bool t_timed = false;

ConnectionOptions connection_options(const ServerOptions& o) {
  using std::chrono::seconds;
  ConnectionOptions c;
  c.max_connections = static_cast<std::size_t>(std::max(4, o.http_threads));
  c.limits.idle = seconds(std::max(1, o.keep_alive_seconds));
  c.limits.head = seconds(std::max(1, o.head_timeout_seconds));
  c.limits.request = seconds(std::max(1, o.request_timeout_seconds));
  c.limits.max_head_bytes = o.max_header_bytes;
  c.limits.max_header_fields = o.max_header_fields;
  return c;
}

/// Answers an exception that escaped a handler with a problem document; the detail stays in
/// the log (0.11.4 would otherwise put e.what() into an EXCEPTION_WHAT header).
void answer_exception(const Request& req, Response& res, std::exception_ptr ep) {
  std::string what = "unknown exception";
  bool store_down = false;
  try {
    if (ep) std::rethrow_exception(ep);
  } catch (const jobs::StoreError& e) {
    what = e.what();
    store_down = true;
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  jobs::log_line("http", "error in " + req.method + " " + loggable(req.path) + ": " + loggable(what));
  ranges_of(req).clear();
  res.headers.clear();
  if (store_down) {
    res.set_header("Retry-After", "10");
    return send_problem(res, 503, our_type("store-unavailable"), "Service unavailable",
                        "the job store cannot be used right now; retry later", req.path);
  }
  send_problem(res, 500, our_type("internal-error"), "Internal server error",
               "the request failed inside the service; its log has the details", req.path);
}

/// Fills in a problem document for errors the library produced itself (unknown route,
/// malformed request or Range header, payload limit); never replaces one of ours.
/// "GET, HEAD, DELETE": the methods served at a path (HEAD wherever GET is).
std::string allow_header(const std::vector<std::string>& methods) {
  std::string out;
  for (const auto& m : methods) {
    out += (out.empty() ? "" : ", ") + m;
    if (m == "GET") out += ", HEAD";
  }
  return out;
}

Handled answer_library_error(const RouteTable& routes, const Request& req, Response& res) {
  if (const ConnectionStream* s = GuardedServer::current_stream(); s && s->deadline_passed()) {
    res.status = 408;  // the body did not arrive in time; the rest of it must not be parsed
    res.body.clear();
    GuardedServer::close_after_response();
    send_problem(res, 408, our_type("request-timeout"), "Request timeout",
                 "the request body did not arrive within the request deadline", req.path);
    res.set_header("Connection", "close");
    return Handled::Handled;
  }
  if (res.content_provider_) return Handled::Unhandled;
  if (!res.body.empty()) return Handled::Handled;
  if (res.status == 404) {  // no route took it: a known path with another method is a 405
    const auto methods = routes.methods_at(req.path);
    if (!methods.empty()) {
      res.status = 405;
      res.set_header("Allow", allow_header(methods));
    }
  }
  struct Known {
    int status;
    const char* type;
    const char* title;
    const char* detail;
  };
  static const Known known[] = {
      {400, "bad-request", "Bad request", "the request could not be parsed"},
      {404, "not-found", "Not found", "no such resource; see /openapi.json"},
      {405, "method-not-allowed", "Method not allowed", "this resource does not support the method"},
      {413, "payload-too-large", "Payload too large", "the request body exceeds the limit"},
      {414, "uri-too-long", "URI too long", "the request target is too long"},
      {416, "range-not-satisfiable", "Range not satisfiable", "invalid Range header"},
  };
  // Handled: the library then sets Content-Length (ranges were cleared on every error path).
  for (const auto& k : known)
    if (k.status == res.status) {
      send_problem(res, k.status, our_type(k.type), k.title, k.detail, req.path);
      return Handled::Handled;
    }
  send_problem(res, res.status, our_type("error"), "Error", "the request failed", req.path);
  return Handled::Handled;
}

/// One line per request: client, request line, status, bytes, time since the gate saw it.
void log_request(const Request& req, const Response& res, double seconds) {
  char ms[32] = "-";
  if (seconds >= 0) std::snprintf(ms, sizeof ms, "%.1fms", seconds * 1000);
  const size_t bytes = res.body.empty() ? res.content_length_ : res.body.size();
  jobs::log_line("http", req.remote_addr + " \"" + req.method + " " + loggable(req.path) + "\" " +
                             std::to_string(res.status) + " " + std::to_string(bytes) + "B " + ms);
}

/// The metrics label of a request's method: the methods of HTTP/1.1, else "other".
std::string method_label(const std::string& m) {
  for (const char* known : {"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})
    if (m == known) return m;
  return "other";
}

}  // namespace

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

struct HttpServer::Impl {
  ApiContext ctx;
  CallbackNotifier callbacks;
  GuardedServer http;
  std::thread thread;
  std::atomic<bool> listening{false};
  std::atomic<bool> listen_returned{false};

  Impl(jobs::JobService& s, ServerOptions o, WorkerFacts w)
      : ctx(s, std::move(o), std::move(w)),
        callbacks(ctx.opt.callbacks, [this](const std::string& id) { return callback_status(id); }),
        http(connection_options(ctx.opt)) {
    ctx.connections = &http.counters();
    ctx.callbacks = &callbacks;
    follow_subscribed_jobs();
    add_process_routes(ctx);
    add_job_routes(ctx);
    add_download_routes(ctx);
    add_archive_routes(ctx);
    add_service_routes(ctx);
    add_page_routes(ctx);
    configure();
    ctx.routes.install(http);
  }

  /// After each response: the log line and the metrics (route template, never the raw path).
  void observe(const Request& req, const Response& res) {
    double seconds = -1;
    if (t_timed) {
      seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
      t_timed = false;
    }
    log_request(req, res, seconds);
    const Route* route = RouteTable::current();
    if (!route) route = ctx.routes.find(req.method == "HEAD" ? "GET" : req.method, req.path);
    ctx.metrics.observe(route ? RouteTable::document_path(route->path) : "unmatched",
                        method_label(req.method), res.status, std::max(0.0, seconds));
    RouteTable::clear_current();
  }

  /// The status document a callback carries (links from --base-url, else the bound address).
  std::optional<json> callback_status(const std::string& id) {
    const auto job = ctx.svc.get(id, jobs::Viewer::all());  // the subscriber's own job
    if (!job) return std::nullopt;
    const std::string base = !ctx.opt.base_url.empty() ? ctx.opt.base_url
                                                       : "http://" + ctx.opt.host + ":" + std::to_string(ctx.port);
    return ctx.status_of(*job, base);
  }

  /// After a restart: the unfinished jobs whose request names a subscriber.
  void follow_subscribed_jobs() {
    jobs::ListQuery q(jobs::Viewer::all());
    q.statuses = {jobs::JobStatus::Accepted, jobs::JobStatus::Running};
    q.limit = 1000;
    for (;;) {
      const auto page = ctx.svc.list(q);
      for (const auto& j : page.jobs)
        if (j.request.is_object() && j.request.contains("subscriber")) callbacks.track(j.id, j.request["subscriber"]);
      if (!page.next_before) break;
      q.before_seq = page.next_before;
    }
    callbacks.start();
  }

  void configure() {
    http.set_read_timeout(5, 0);
    http.set_write_timeout(5, 0);
    http.set_payload_max_length(ctx.svc.limits().max_body_bytes);

    auto gate = [this](const Request& req, Response& res) {
      t_start = Clock::now();
      t_timed = true;
      RouteTable::clear_current();
      return gate_request(ctx, req, res);
    };
    http.set_pre_routing_handler(gate);
    http.set_expect_100_continue_handler([gate](const Request& req, Response& res) {
      return gate(req, res) == Handled::Handled ? res.status : 100;
    });
    http.set_exception_handler(answer_exception);
    http.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const Request& req, Response& res) { return answer_library_error(ctx.routes, req, res); }));
    http.set_logger([this](const Request& req, const Response& res) { observe(req, res); });
    // a response that says Connection: close (an unread body is on the wire) ends the connection
    http.set_post_routing_handler([](const Request&, Response& res) {
      if (res.get_header_value("Connection") == "close") GuardedServer::close_after_response();
    });
  }
};

HttpServer::HttpServer(jobs::JobService& service, ServerOptions options, WorkerFacts workers)
    : impl_(std::make_unique<Impl>(service, std::move(options), std::move(workers))) {}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind() {
  auto& i = *impl_;
  const ServerOptions& opt = i.ctx.opt;
  i.ctx.port = opt.port == 0 ? i.http.bind_to_any_port(opt.host)
                             : (i.http.bind_to_port(opt.host, opt.port) ? opt.port : -1);
  if (i.ctx.port < 0)
    throw std::runtime_error("cannot listen on " + opt.host + ":" + std::to_string(opt.port));
  i.http.widen_backlog(512);
  if (!is_loopback(opt.host) && !opt.tokens.enabled())
    jobs::log_line("http", "warning: listening on " + opt.host + ":" + std::to_string(i.ctx.port) +
                               " without --token-file: anyone who can reach this address can "
                               "submit, read and cancel jobs; use tokens and a TLS proxy in front "
                               "(README: Production deployment)");
  return i.ctx.port;
}

bool HttpServer::listen() {
  impl_->listening = true;
  const bool ok = impl_->http.listen_after_bind();
  impl_->listen_returned = true;
  return ok;
}

int HttpServer::start() {
  const int p = bind();
  impl_->thread = std::thread([this] { listen(); });
  while (!impl_->http.is_running() && !impl_->listen_returned)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return p;
}

void HttpServer::stop() {
  auto& i = *impl_;
  i.callbacks.stop();
  if (i.listening) {
    // stop() only takes once listen_after_bind() has set is_running; repeat until it returned.
    while (!i.listen_returned) {
      i.http.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  if (i.thread.joinable()) i.thread.join();
}

int HttpServer::port() const { return impl_->ctx.port; }

const RouteTable& HttpServer::routes() const { return impl_->ctx.routes; }

}  // namespace sphdrop::server
