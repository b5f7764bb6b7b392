// Test helpers for the HTTP service: an in-process service on 127.0.0.1 and a free port (real
// SQLite store, real worker pool running run_simulation, real HTTP server), raw HTTP requests
// for what httplib's client will not send (chunked bodies, '..' in paths), and polling.
#pragma once

#include "../jobs/temp_dir.h"
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "jobs/worker_pool.h"
#include "render/frame_sink.h"
#include "server/http_server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

namespace sphdrop::testing {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct ServiceOptions {
  int workers = 2;
  bool start_workers = true;
  jobs::Limits limits;
  std::vector<std::string> tokens;
};

class LiveService {
 public:
  explicit LiveService(ServiceOptions o = {})
      : dir_("http"),
        store_(dir_.path() / "jobs.db"),
        artifacts_(dir_.path() / "jobs"),
        options_(o) {
    jobs::WorkerOptions wo;
    wo.workers = o.workers;
    wo.threads_per_job = 1;
    wo.max_wall_seconds = o.limits.max_wall_seconds;
    wo.max_job_bytes = static_cast<std::uintmax_t>(o.limits.max_job_bytes);
    wo.node = "test";
    pool_ = std::make_unique<jobs::WorkerPool>(
        store_, artifacts_, jobs::default_runner(),
        [](const RunConfig& c) { return render::make_frame_sink(c); }, wo);
    service_ = std::make_unique<jobs::JobService>(store_, artifacts_, o.limits);
    service_->set_on_submitted([this] { pool_->wake(); });
    service_->set_on_cancel([this](const std::string& id) { pool_->cancel(id); });
    server::ServerOptions so;
    so.host = "127.0.0.1";
    so.port = 0;
    so.tokens = server::TokenSet::from_tokens(o.tokens);
    server::WorkerFacts facts;
    // a pool that is not started counts as an API-only node (no workers configured)
    facts.configured = o.start_workers ? o.workers : 0;
    facts.alive = [this] { return pool_->alive(); };
    facts.busy = [this] { return pool_->busy(); };
    http_ = std::make_unique<server::HttpServer>(*service_, so, facts);
    port_ = http_->start();
    if (o.start_workers) pool_->start();
  }
  ~LiveService() {
    http_->stop();
    pool_->shutdown();
  }
  LiveService(const LiveService&) = delete;
  LiveService& operator=(const LiveService&) = delete;

  int port() const { return port_; }
  std::string base() const { return "http://127.0.0.1:" + std::to_string(port_); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(5);
    c.set_read_timeout(10);
    if (!options_.tokens.empty()) c.set_bearer_token_auth(options_.tokens.front().c_str());
    return c;
  }
  jobs::WorkerPool& pool() { return *pool_; }
  const server::RouteTable& routes() const { return http_->routes(); }
  jobs::SqliteJobStore& store() { return store_; }
  const jobs::ArtifactStore& artifacts() const { return artifacts_; }
  const std::filesystem::path& dir() const { return dir_.path(); }

 private:
  TempDir dir_;
  jobs::SqliteJobStore store_;
  jobs::ArtifactStore artifacts_;
  ServiceOptions options_;
  std::unique_ptr<jobs::WorkerPool> pool_;
  std::unique_ptr<jobs::JobService> service_;
  std::unique_ptr<server::HttpServer> http_;
  int port_ = -1;
};

inline json parse_body(const httplib::Result& r) {
  if (!r) throw std::runtime_error("no response: " + httplib::to_string(r.error()));
  return json::parse(r->body);
}

/// Polls `pred` until it holds or `seconds` pass.
template <class Pred>
bool eventually(Pred pred, double seconds, int every_ms = 50) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(every_ms));
  }
  return pred();
}

/// The server answers GET /health with 200 within one second (each hostile case ends with it).
inline bool healthy_within_1s(httplib::Client& c) {
  const auto t0 = Clock::now();
  auto r = c.Get("/health");
  return r && r->status == 200 && std::chrono::duration<double>(Clock::now() - t0).count() < 1.0;
}

/// GET /jobs/{id} until its status is one of `wanted` (or `seconds` pass); returns the last body.
inline json wait_status(httplib::Client& c, const std::string& id,
                        std::initializer_list<const char*> wanted, double seconds) {
  json last;
  eventually(
      [&] {
        auto r = c.Get(("/jobs/" + id).c_str());
        if (!r || r->status != 200) return false;
        last = json::parse(r->body);
        for (const char* w : wanted)
          if (last["status"] == w) return true;
        return false;
      },
      seconds, 100);
  return last;
}

inline std::string submit_body(const json& inputs) { return json{{"inputs", inputs}}.dump(); }

/// POSTs a run configuration; returns the jobID (fails the test otherwise).
inline std::string submit(httplib::Client& c, const json& inputs) {
  auto r = c.Post("/processes/sph-drop/execution", submit_body(inputs), "application/json");
  if (!r || r->status != 201)
    throw std::runtime_error("submit failed: " + (r ? std::to_string(r->status) + " " + r->body : "no response"));
  return json::parse(r->body)["jobID"];
}

/// One raw HTTP/1.1 exchange: sends `request` verbatim, returns the whole response (headers and
/// the Content-Length body).
inline std::string raw_request(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket");
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    throw std::runtime_error("connect");
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  std::string resp;
  char buf[8192];
  size_t want = std::string::npos;
  for (;;) {
    const auto hdr_end = resp.find("\r\n\r\n");
    if (hdr_end != std::string::npos && want == std::string::npos) {
      const std::string head = resp.substr(0, hdr_end);
      std::string lower = head;
      for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      const auto cl = lower.find("content-length:");
      want = hdr_end + 4 + (cl == std::string::npos ? 0 : std::stoul(head.substr(cl + 15)));
    }
    if (want != std::string::npos && resp.size() >= want) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    resp.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return resp;
}

inline int raw_status(const std::string& response) {
  if (response.size() < 12 || response.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::stoi(response.substr(9, 3));
}

inline json raw_body_json(const std::string& response) {
  const auto p = response.find("\r\n\r\n");
  return json::parse(p == std::string::npos ? "" : response.substr(p + 4), nullptr, false);
}

inline std::string raw_header(const std::string& response, const std::string& name) {
  const auto end = response.find("\r\n\r\n");
  std::string head = response.substr(0, end);
  std::string lower = head, key = name + ":";
  for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (auto& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto p = lower.find("\r\n" + key);
  if (p == std::string::npos) return "";
  const auto v = p + 2 + key.size();
  std::string value = head.substr(v, head.find("\r\n", v) - v);
  while (!value.empty() && value.front() == ' ') value.erase(0, 1);
  return value;
}

}  // namespace sphdrop::testing
