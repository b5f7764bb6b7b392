// libFuzzer harness of the request path: bytes as the body of POST /processes/sph-drop/execution
// through the request gate and the real route handler (JSON parsing under the nesting limit, the
// envelope checks, schema validation, limits, from_job resolution) into JobService::submit with
// a throwaway SQLite store. Invariants: every answer is one of the documented statuses with a
// JSON body; a problem document has type, title, status and, for 400, pointers.
#include "jobs/artifacts.h"
#include "jobs/job_service.h"
#include "jobs/log.h"
#include "jobs/sqlite_job_store.h"
#include "server/api_context.h"
#include "server/request_gate.h"

#include <httplib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace sphdrop;

fs::path scratch_dir() {
  const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  fs::path dir = base / ("sphdrop-fuzz-submit-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Fixture {
  fs::path dir = scratch_dir();
  jobs::SqliteJobStore store{dir / "jobs.db"};
  jobs::ArtifactStore artifacts{dir / "jobs"};
  jobs::Limits limits = [] {
    jobs::Limits l;
    l.max_queued = 500;  // then 503: the store stays small and the queue-full path is covered
    return l;
  }();
  jobs::JobService svc{store, artifacts, limits};
  server::ApiContext ctx{svc, server::ServerOptions{}, server::WorkerFacts{}};
  const server::Route* route = nullptr;
  std::regex pattern;

  Fixture() {
    jobs::set_log_sink([](const std::string&) {});
    server::add_process_routes(ctx);
    server::add_job_routes(ctx);
    route = ctx.routes.find("POST", "/processes/sph-drop/execution");
    if (!route) std::abort();
    pattern = std::regex(server::RouteTable::routing_pattern(route->path));
  }
  ~Fixture() { fs::remove_all(dir); }
};

void require(bool ok, const char* what, const httplib::Response& res) {
  if (ok) return;
  std::fprintf(stderr, "invariant broken: %s (status %d): %s\n", what, res.status, res.body.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  httplib::Request req;
  req.method = "POST";
  req.path = "/processes/sph-drop/execution";
  req.body.assign(reinterpret_cast<const char*>(data), size);
  req.set_header("Content-Type", "application/json");
  req.set_header("Content-Length", std::to_string(size));
  httplib::Response res;
  if (server::gate_request(f.ctx, req, res) == httplib::Server::HandlerResponse::Unhandled) {
    std::regex_match(req.path, req.matches, f.pattern);
    f.route->handler(req, res);
  }
  static const std::set<int> documented = {201, 400, 413, 422, 503};
  require(documented.count(res.status) == 1, "undocumented status", res);
  const auto doc = nlohmann::json::parse(res.body, nullptr, false);
  require(doc.is_object(), "the body is a JSON object", res);
  if (res.status != 201) {
    require(doc.contains("type") && doc.contains("title") && doc.value("status", 0) == res.status,
            "a problem document", res);
    if (res.status == 400) require(doc.value("errors", nlohmann::json()).is_array(), "errors listed", res);
  } else {
    require(doc.value("status", "") == "accepted" && doc.contains("jobID"), "a statusInfo", res);
  }
  return 0;
}
