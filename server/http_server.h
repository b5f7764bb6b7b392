// The HTTP front of the service (cpp-httplib 0.11.4): routes of OGC API - Processes - Part 1,
// our extras (/jobs/{id}/outputs, /health, /service-info, /openapi.json), problem+json errors,
// request gating (body limits, chunked and compressed bodies, bearer tokens) and one log line
// per request. Handlers only touch JobService; simulations never run on HTTP threads.
//
// Layout: route_table.* (the one table: registration and the OpenAPI paths), api_context.*
// (what handlers share), routes_processes/jobs/downloads/service.cpp (the route groups),
// request_gate.* (refusals before routing), openapi.* and documents.* (the JSON documents).
#pragma once

#include "jobs/job_service.h"
#include "server/auth.h"
#include "server/callbacks.h"
#include "server/route_table.h"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace sphdrop::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;        // 0: any free port (see HttpServer::port())
  int http_threads = 512;  // connections served at once, one thread each; more get 503
  int keep_alive_seconds = 5;      // a connection without a request starting is closed
  int head_timeout_seconds = 10;   // a request's line and headers must arrive within this
  int request_timeout_seconds = 60;  // ... and its body within this (from its first byte)
  std::size_t max_header_bytes = 64 * 1024;  // request line + header fields; more: 431
  std::size_t max_header_fields = 100;       // more: 431
  std::size_t max_json_depth = 32;           // nested arrays/objects in a body; deeper: 400
  std::string base_url;   // "http://host:port" for links; empty: from the Host header
  TokenSet tokens;        // empty: no authentication
  std::filesystem::path presets_dir;  // example configurations for the pages' form (/presets)
  CallbackPolicy callbacks;           // whom `subscriber` URLs may name (loopback by default)
};

/// Live facts about the workers, for /health and /service-info.
struct WorkerFacts {
  int configured = 1;
  int threads_per_job = 1;
  std::function<int()> alive;  // threads inside their loop
  std::function<int()> busy;   // threads running a job
};

/// True for addresses only this machine can reach (127.0.0.0/8, ::1, localhost).
bool is_loopback(const std::string& host);

class HttpServer {
 public:
  HttpServer(jobs::JobService& service, ServerOptions options, WorkerFacts workers);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds the listening socket; returns the port. Throws std::runtime_error. Logs a warning
  /// when the address is not loopback and no tokens are configured.
  int bind();
  /// Serves until stop(); call after bind(), on the thread that should accept.
  bool listen();
  /// bind() + listen() on an own thread; returns once the server accepts connections.
  int start();
  /// Stops accepting and waits for in-flight requests; safe from any thread, idempotent.
  /// (0.11.4: stop() is a no-op before listen() set is_running, so it retries until it took.)
  void stop();
  int port() const;
  /// Every route the server serves; the same table writes /openapi.json.
  const RouteTable& routes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sphdrop::server
