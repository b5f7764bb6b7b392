// `sphdrop serve --port 8080 --data DIR [--workers N] [--token-file F] ...`: the HTTP job
// service. SIGTERM/SIGINT drain it: stop accepting, stop the running jobs at a checkpoint and
// give them back to the queue (they resume at the next start), exit 0.
#include "app/commands.h"
#include "jobs/artifacts.h"
#include "jobs/job_service.h"
#include "jobs/log.h"
#include "jobs/sqlite_job_store.h"
#include "jobs/worker_pool.h"
#include "render/frame_sink.h"
#include "server/http_server.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace sphdrop::cli {

namespace {

namespace fs = std::filesystem;

const char* kServeHelp =
    "usage: sphdrop serve --data DIR [--port 8080] [--host 127.0.0.1] [--workers N]\n"
    "                     [--token-file F] [options]\n\n"
    "Starts the HTTP job service (OGC API - Processes - Part 1: Core): POST a run\n"
    "configuration to /processes/sph-drop/execution, poll /jobs/{id}, download from\n"
    "/jobs/{id}/outputs/{name}. Jobs are stored in DIR/jobs.db (SQLite) and run in\n"
    "DIR/jobs/<jobID>/; accepted and running jobs survive a restart, even after kill -9.\n\n"
    "  --data DIR               data directory (created); one server per directory\n"
    "  --port N                 TCP port (default 8080; 0 picks a free one)\n"
    "  --host H                 address to listen on (default 127.0.0.1)\n"
    "  --port-file F            write the bound port to F once listening\n"
    "  --base-url URL           public URL for links, e.g. https://sph.example.org (default:\n"
    "                           the address each connection reached; never the Host header)\n"
    "  --workers N              simulations at once (default 1)\n"
    "  --threads-per-job N      OpenMP threads per simulation (default cores / workers)\n"
    "  --http-threads N         HTTP connections served at once, one thread each; more are\n"
    "                           answered 503 (default 512)\n"
    "  --token-file F           require Authorization: Bearer <token>; F holds one token\n"
    "                           per line ('#' comments). /health stays open\n"
    "limits (listed at /service-info):\n"
    "  --max-body-bytes N       request body limit (default 262144)\n"
    "  --max-particles N        particles per job (default 20000)\n"
    "  --max-particle-steps X   particles x steps per job (default 2e9)\n"
    "  --max-queued N           accepted jobs waiting; more get 503 + Retry-After (default 100)\n"
    "  --max-wall-seconds S     wall time per job; then failed, kind timeout (default 21600)\n"
    "HTTP connections (hostile clients; a proxy in front should be stricter):\n"
    "  --keep-alive-seconds S   idle connection closed after S (default 5)\n"
    "  --head-timeout S         request line and headers within S, else 408 (default 10)\n"
    "  --request-timeout S      whole request body within S of its start, else 408 (default 60)\n"
    "  --max-header-bytes N     request line + headers; more: 431 (default 65536)\n"
    "  --max-header-fields N    header fields; more: 431 (default 100)\n"
    "  --max-json-depth N       nesting of arrays/objects in a body; deeper: 400 (default 32)\n";

struct Args {
  fs::path data;
  server::ServerOptions server;
  jobs::Limits limits;
  int workers = 1;
  int threads_per_job = 0;
  std::string token_file, port_file;
};

long long to_integer(const std::string& name, const std::string& v, long long lo, long long hi) {
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end || n < lo || n > hi)
    throw std::runtime_error(name + " must be an integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return n;
}

double to_number(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !(x > 0) || x > 1e300)
    throw std::runtime_error(name + " must be a positive number");
  return x;
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kServeHelp, stdout);
      return false;
    } else if (arg == "--data") {
      a.data = value();
    } else if (arg == "--port") {
      a.server.port = static_cast<int>(to_integer(arg, value(), 0, 65535));
    } else if (arg == "--host") {
      a.server.host = value();
    } else if (arg == "--port-file") {
      a.port_file = value();
    } else if (arg == "--base-url") {
      a.server.base_url = value();
      while (!a.server.base_url.empty() && a.server.base_url.back() == '/') a.server.base_url.pop_back();
      const std::string& u = a.server.base_url;
      const bool scheme = u.rfind("http://", 0) == 0 || u.rfind("https://", 0) == 0;
      if (!scheme || u.find_first_of(" \t\r\n\"<>\\") != std::string::npos || u.size() > 200)
        throw std::runtime_error("--base-url must be an http:// or https:// URL without spaces");
    } else if (arg == "--workers") {
      a.workers = static_cast<int>(to_integer(arg, value(), 1, 256));
    } else if (arg == "--threads-per-job") {
      a.threads_per_job = static_cast<int>(to_integer(arg, value(), 1, 1024));
    } else if (arg == "--http-threads") {
      a.server.http_threads = static_cast<int>(to_integer(arg, value(), 4, 1024));
    } else if (arg == "--keep-alive-seconds") {
      a.server.keep_alive_seconds = static_cast<int>(to_integer(arg, value(), 1, 3600));
    } else if (arg == "--head-timeout") {
      a.server.head_timeout_seconds = static_cast<int>(to_integer(arg, value(), 1, 3600));
    } else if (arg == "--request-timeout") {
      a.server.request_timeout_seconds = static_cast<int>(to_integer(arg, value(), 1, 86400));
    } else if (arg == "--max-header-bytes") {
      a.server.max_header_bytes = static_cast<size_t>(to_integer(arg, value(), 1024, 1 << 20));
    } else if (arg == "--max-header-fields") {
      a.server.max_header_fields = static_cast<size_t>(to_integer(arg, value(), 8, 10000));
    } else if (arg == "--max-json-depth") {
      a.server.max_json_depth = static_cast<size_t>(to_integer(arg, value(), 8, 1000));
    } else if (arg == "--token-file") {
      a.token_file = value();
    } else if (arg == "--max-body-bytes") {
      a.limits.max_body_bytes = static_cast<size_t>(to_integer(arg, value(), 1024, 64LL << 20));
    } else if (arg == "--max-particles") {
      a.limits.max_particles = static_cast<long>(to_integer(arg, value(), 1, 50'000'000));
    } else if (arg == "--max-particle-steps") {
      a.limits.max_particle_steps = to_number(arg, value());
    } else if (arg == "--max-queued") {
      a.limits.max_queued = static_cast<long>(to_integer(arg, value(), 1, 1'000'000));
    } else if (arg == "--max-wall-seconds") {
      a.limits.max_wall_seconds = to_number(arg, value());
    } else {
      throw std::runtime_error("unknown option " + arg + " (see sphdrop serve --help)");
    }
  }
  if (a.data.empty()) throw std::runtime_error("missing --data DIR (see --help)");
  return true;
}

/// One server per data directory: an advisory lock the kernel drops when the process dies.
int lock_data_dir(const fs::path& dir) {
  const fs::path lock = dir / "serve.lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + lock.string());
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error("another sphdrop serve is using " + dir.string());
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::write(fd, pid.data(), pid.size()) < 0) {
    // the pid is informative only
  }
  return fd;
}

std::string node_name() {
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(::getpid()) + ":" +
         std::to_string(jobs::now_ms() % 100000000);
}

}  // namespace

int cmd_serve(int argc, char** argv) {
  Args a;
  try {
    if (!parse(argc, argv, a)) return 0;
    if (!a.token_file.empty()) a.server.tokens = server::TokenSet::from_file(a.token_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop serve: %s\n", e.what());
    return 2;
  }
  if (!a.token_file.empty()) {
    std::error_code ec;
    const auto perms = fs::status(a.token_file, ec).permissions();
    if (!ec && (perms & (fs::perms::group_read | fs::perms::others_read)) != fs::perms::none)
      jobs::log_line("serve", "warning: token file " + a.token_file +
                                  " is readable by group or others (chmod 600 it)");
  }

  // Signals are taken by sigwait below; block them before any thread exists so that every
  // thread (HTTP, workers, OpenMP) inherits the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    fs::create_directories(a.data / "jobs");
    const int lock_fd = lock_data_dir(a.data);
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = a.threads_per_job > 0 ? a.threads_per_job : std::max(1, hw / a.workers);

    jobs::SqliteJobStore store(a.data / "jobs.db");
    jobs::ArtifactStore artifacts(a.data / "jobs");
    if (int n = store.requeue_all_running("re-queued at start-up; resumes from its last checkpoint"))
      jobs::log_line("serve", std::to_string(n) + " job(s) left running by the previous process re-queued");

    jobs::WorkerOptions wo;
    wo.workers = a.workers;
    wo.threads_per_job = threads;
    wo.max_wall_seconds = a.limits.max_wall_seconds;
    wo.node = node_name();
    jobs::WorkerPool pool(store, artifacts, jobs::default_runner(),
                          // FRAME SINK: the render module's sink (a no-op until it lands on main)
                          [](const RunConfig& c) { return sphdrop::render::make_frame_sink(c); },
                          wo);
    jobs::JobService service(store, artifacts, a.limits);
    service.set_on_submitted([&pool] { pool.wake(); });
    service.set_on_cancel([&pool](const std::string& id) { pool.cancel(id); });

    server::WorkerFacts facts;
    facts.configured = a.workers;
    facts.threads_per_job = threads;
    facts.alive = [&pool] { return pool.alive(); };
    facts.busy = [&pool] { return pool.busy(); };
    server::HttpServer http(service, a.server, facts);
    const int port = http.bind();
    pool.start();

    std::thread listener([&http] { http.listen(); });
    jobs::log_line("serve", "listening on http://" + a.server.host + ":" + std::to_string(port) +
                                " data=" + a.data.string() + " workers=" + std::to_string(a.workers) +
                                " threads/job=" + std::to_string(threads) +
                                (a.server.tokens.enabled() ? " auth=bearer" : " auth=none"));
    if (!a.port_file.empty()) {
      const fs::path tmp = a.port_file + ".tmp";
      std::ofstream(tmp) << port << "\n";
      fs::rename(tmp, a.port_file);
    }

    int sig = 0;
    sigwait(&stop_signals, &sig);
    jobs::log_line("serve", std::string(sig == SIGTERM ? "SIGTERM" : "SIGINT") +
                                ": draining (no new requests; running jobs checkpoint and go "
                                "back to the queue)");
    http.stop();
    listener.join();
    pool.shutdown();
    jobs::log_line("serve", "stopped");
    ::close(lock_fd);
    return 0;
  } catch (const std::exception& e) {
    jobs::log_line("serve", std::string("fatal: ") + e.what());
    return 1;
  }
}

}  // namespace sphdrop::cli
