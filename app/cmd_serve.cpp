// `sphdrop serve --port 8080 --data DIR [--workers N] [--store URL] [--token-file F] ...`: the
// HTTP job service. SIGTERM/SIGINT drain it: stop accepting, stop the running jobs at a
// checkpoint and give them back to the queue (they resume at the next start), exit 0.
// With --store postgresql://... it is one node of several (--workers 0: API only).
#include "app/commands.h"
#include "app/node_roles.h"
#include "app/self_analyze.h"
#include "jobs/artifacts.h"
#include "jobs/disk_reserve.h"
#include "jobs/job_service.h"
#include "jobs/log.h"
#include "jobs/lease_reaper.h"
#include "jobs/retention.h"
#include "jobs/sweep_assembler.h"
#include "jobs/worker_pool.h"
#include "render/frame_sink.h"
#include "server/http_server.h"
#include "sweep/sweep_sheet.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <sstream>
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
    "DIR/jobs/<jobID>/; accepted and running jobs survive a restart, even after kill -9.\n"
    "With --store postgresql://... several nodes share one queue: API nodes (--workers 0)\n"
    "and `sphdrop worker` nodes, DIR being a volume that every node mounts.\n\n"
    "  --data DIR               data directory (created); one server per directory unless\n"
    "                           --store is PostgreSQL (then a shared volume)\n"
    "  --store SPEC             job store: sqlite:PATH (default DIR/jobs.db) or\n"
    "                           postgresql://user@host:port/db (or $SPHDROP_STORE; passwords\n"
    "                           from ~/.pgpass or $PGPASSWORD, never on the command line)\n"
    "  --store-wait S           wait up to S s for PostgreSQL at start (default 60)\n"
    "  --lease-seconds S        a worker silent this long loses its job to another (default\n"
    "                           60; 30 with PostgreSQL)\n"
    "  --port N                 TCP port (default 8080; 0 picks a free one)\n"
    "  --host H                 address to listen on (default 127.0.0.1)\n"
    "  --port-file F            write the bound port to F once listening\n"
    "  --base-url URL           public URL for links, e.g. https://sph.example.org (default:\n"
    "                           the address each connection reached; never the Host header)\n"
    "  --workers N              simulations at once (default 1; 0: API only, a shared store)\n"
    "  --threads-per-job N      OpenMP threads per simulation (default cores / workers)\n"
    "  --http-threads N         HTTP connections served at once, one thread each; more are\n"
    "                           answered 503 (default 512)\n"
    "  --token-file F           require Authorization: Bearer <token>; F holds one token per\n"
    "                           line: TOKEN [name=NAME] [admin] ('#' comments). Each principal\n"
    "                           (NAME, else token-<line>) sees only its own jobs; admin sees\n"
    "                           all. /health stays open\n"
    "  --retention-days X       remove finished jobs (records and files) X days after they\n"
    "                           finished; they answer 410 for X days more (default: keep)\n"
    "  --callback-allow HOSTS   hosts (comma-separated names or addresses) that a job's\n"
    "                           subscriber URLs may name (default: loopback only)\n"
    "  --presets DIR            example configurations the HTML form offers (default\n"
    "                           /usr/share/sphdrop/examples, else the source tree's examples)\n"
    "limits (listed at /service-info):\n"
    "  --max-body-bytes N       request body limit (default 262144)\n"
    "  --max-particles N        particles per job (default 20000)\n"
    "  --max-particle-steps X   particles x steps per job (default 2e9)\n"
    "  --max-queued N           accepted jobs waiting; more get 503 + Retry-After (default 100)\n"
    "  --max-wall-seconds S     wall time per job; then failed, kind timeout (default 21600)\n"
    "  --max-job-bytes N        estimated outputs per job at submission, and its disk quota\n"
    "                           while it runs; then failed, kind resource (default 2147483648)\n"
    "  --max-frame-pixels N     width x height of a frame (default 8294400, 3840 x 2160)\n"
    "  --max-frame-paint X      pixels painted per frame, canvas plus discs (default 2.5e8)\n"
    "  --max-render-pixels X    pixels painted over all frames of a job (default 1e11)\n"
    "  --min-free-bytes N       submissions get 507 while the data directory has less free\n"
    "                           (default 67108864)\n"
    "  --disk-reserve-bytes N   space kept in DIR/.disk-reserve so that a job's end is recorded\n"
    "                           on a full disk (default 8388608; 0 = none)\n"
    "quotas per principal (429 + Retry-After; default: none):\n"
    "  --quota-queued N         accepted jobs\n"
    "  --quota-active N         accepted and running jobs\n"
    "  --quota-bytes N          disk taken by its jobs' folders plus the new job's estimate\n"
    "  --max-sweep-points N     points (child jobs) of one sph-drop-sweep job (default 64)\n"
    "  --max-archive-bytes N    output bytes put into one outputs.zip (default 4 GiB)\n"
    "HTTP connections (hostile clients; a proxy in front should be stricter):\n"
    "  --keep-alive-seconds S   idle connection closed after S (default 5)\n"
    "  --head-timeout S         request line and headers within S, else 408 (default 10)\n"
    "  --request-timeout S      whole request body within S of its start, else 408 (default 60)\n"
    "  --max-header-bytes N     request line + headers; more: 431 (default 65536)\n"
    "  --max-header-fields N    header fields; more: 431 (default 100)\n"
    "  --max-json-depth N       nesting of arrays/objects in a body; deeper: 400 (default 32)\n";

struct Args {
  fs::path data;
  std::string store;
  double store_wait = 60;
  double lease_seconds = 0;  // 0: the role's default
  server::ServerOptions server;
  jobs::Limits limits;
  int workers = 1;
  int threads_per_job = 0;
  std::string token_file, port_file;
  std::uintmax_t disk_reserve_bytes = 8ull << 20;
  double retention_days = 0;  // 0: keep
};

double to_number(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !(x > 0) || x > 1e300)
    throw std::runtime_error(name + " must be a positive number");
  return x;
}

/// The installed examples (the image's /usr/share/sphdrop/examples), else the source tree's
/// next to a build folder (build/app/sphdrop -> examples/).
fs::path default_presets_dir() {
  std::error_code ec;
  if (fs::is_directory("/usr/share/sphdrop/examples", ec)) return "/usr/share/sphdrop/examples";
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path())
    if (fs::is_regular_file(dir / "examples" / "quick-demo.json", ec)) return dir / "examples";
  return {};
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
      a.workers = static_cast<int>(to_integer(arg, value(), 0, 256));
    } else if (arg == "--store") {
      a.store = value();
    } else if (arg == "--store-wait") {
      a.store_wait = to_number(arg, value());
    } else if (arg == "--lease-seconds") {
      a.lease_seconds = to_number(arg, value());
      if (a.lease_seconds < 2 || a.lease_seconds > 3600)
        throw std::runtime_error("--lease-seconds must be in [2, 3600]");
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
    } else if (arg == "--max-job-bytes") {
      a.limits.max_job_bytes = static_cast<double>(to_integer(arg, value(), 1 << 16, 1LL << 50));
    } else if (arg == "--max-frame-pixels") {
      a.limits.max_frame_pixels = static_cast<double>(to_integer(arg, value(), 256, 8192LL * 8192));
    } else if (arg == "--max-frame-paint") {
      a.limits.max_frame_paint = to_number(arg, value());
    } else if (arg == "--max-render-pixels") {
      a.limits.max_render_pixels = to_number(arg, value());
    } else if (arg == "--min-free-bytes") {
      a.limits.min_free_bytes = static_cast<std::uintmax_t>(to_integer(arg, value(), 0, 1LL << 50));
    } else if (arg == "--retention-days") {
      a.retention_days = to_number(arg, value());
    } else if (arg == "--quota-queued") {
      a.limits.owner_max_queued = static_cast<long>(to_integer(arg, value(), 1, 1'000'000));
    } else if (arg == "--quota-active") {
      a.limits.owner_max_active = static_cast<long>(to_integer(arg, value(), 1, 1'000'000));
    } else if (arg == "--quota-bytes") {
      a.limits.owner_max_bytes = static_cast<double>(to_integer(arg, value(), 1 << 16, 1LL << 50));
    } else if (arg == "--disk-reserve-bytes") {
      a.disk_reserve_bytes = static_cast<std::uintmax_t>(to_integer(arg, value(), 0, 1LL << 40));
    } else if (arg == "--callback-allow") {
      std::stringstream hosts(value());
      std::string host;
      while (std::getline(hosts, host, ','))
        if (!host.empty()) a.server.callbacks.allowed_hosts.push_back(host);
    } else if (arg == "--presets") {
      a.server.presets_dir = value();
    } else if (arg == "--max-archive-bytes") {
      a.limits.max_archive_bytes = static_cast<std::uintmax_t>(to_integer(arg, value(), 1, 1LL << 50));
    } else if (arg == "--max-sweep-points") {
      a.limits.max_sweep_points = static_cast<long>(to_integer(arg, value(), 1, 10'000));
    } else {
      throw std::runtime_error("unknown option " + arg + " (see sphdrop serve --help)");
    }
  }
  if (a.data.empty()) throw std::runtime_error("missing --data DIR (see --help)");
  if (a.server.presets_dir.empty()) a.server.presets_dir = default_presets_dir();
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

/// A sweep's combined sheet (the render module's, for the assembler in jobs/).
void draw_sweep_sheet(const sweep::SweepPlan& plan, const std::vector<fs::path>& runs,
                      const fs::path& out) {
  std::vector<sweep::SheetEntry> entries;
  for (std::size_t i = 0; i < runs.size() && i < plan.points.size(); ++i)
    if (!runs[i].empty()) entries.push_back({runs[i], sweep::point_caption(plan, plan.points[i])});
  sweep::write_sweep_sheet(entries, out);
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
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int threads =
        a.threads_per_job > 0 ? a.threads_per_job : std::max(1, hw / std::max(1, a.workers));

    // Taken before the store opens, so that the store can always record how a job ended.
    jobs::DiskReserve reserve(a.data / ".disk-reserve", a.disk_reserve_bytes);
    if (a.disk_reserve_bytes > 0 && !reserve.held())
      jobs::log_line("serve", "warning: no room for the disk reserve of " +
                                  std::to_string(a.disk_reserve_bytes) + " bytes in " + a.data.string());
    OpenedStore opened = open_store(a.store, a.data, 8 + a.workers, a.store_wait);
    jobs::JobStore& store = *opened.store;
    // An embedded store belongs to this process alone: lock the directory, and whatever was
    // running belonged to a dead predecessor. A shared store has live workers elsewhere.
    const int lock_fd = opened.shared ? -1 : lock_data_dir(a.data);
    if (!opened.shared)
      if (int n = store.requeue_all_running("re-queued at start-up; resumes from its last checkpoint"))
        jobs::log_line("serve", std::to_string(n) + " job(s) left running by the previous process re-queued");
    jobs::ArtifactStore artifacts(a.data / "jobs");

    jobs::WorkerOptions wo;
    wo.workers = a.workers;
    wo.threads_per_job = threads;
    wo.max_wall_seconds = a.limits.max_wall_seconds;
    wo.max_job_bytes = static_cast<std::uintmax_t>(a.limits.max_job_bytes);
    wo.reserve = &reserve;
    wo.node = node_name();
    if (a.lease_seconds > 0) wo.lease_ms = static_cast<jobs::Millis>(a.lease_seconds * 1000);
    else if (opened.shared) wo.lease_ms = 30'000;
    if (opened.shared) wo.reap_every_ms = std::min<jobs::Millis>(5000, wo.lease_ms / 4);
    std::unique_ptr<jobs::WorkerPool> pool;
    std::unique_ptr<jobs::LeaseReaper> reaper;  // an API-only node reaps too
    if (a.workers > 0)
      pool = std::make_unique<jobs::WorkerPool>(
          store, artifacts, jobs::default_runner(),
          // FRAME SINK: the render module's sink (a no-op until it lands on main)
          [](const RunConfig& c) { return sphdrop::render::make_frame_sink(c); }, wo);
    else if (opened.shared)
      reaper = std::make_unique<jobs::LeaseReaper>(store, wo.reap_every_ms);
    jobs::JobService service(store, artifacts, a.limits);
    if (pool) {
      // submissions on any node (PostgreSQL: NOTIFY) wake the idle workers of this one
      store.set_submit_listener([p = pool.get()] { p->wake(); });
      service.set_on_submitted([p = pool.get()] { p->wake(); });
      service.set_on_cancel([p = pool.get()](const std::string& id) { p->cancel(id); });
    }
    std::optional<jobs::Retention> retention;
    if (a.retention_days > 0) retention.emplace(service, a.retention_days);

    jobs::SweepHooks sweep_hooks;
    sweep_hooks.analyze = analyze_with_self;
    sweep_hooks.draw_sheet = draw_sweep_sheet;
    jobs::SweepAssemblerOptions so;
    so.node = wo.node;
    jobs::SweepAssembler sweeps(store, artifacts, sweep_hooks, so);

    server::WorkerFacts facts;
    facts.configured = a.workers;
    facts.threads_per_job = threads;
    facts.alive = [p = pool.get()] { return p ? p->alive() : 0; };
    facts.busy = [p = pool.get()] { return p ? p->busy() : 0; };
    server::HttpServer http(service, a.server, facts);
    const int port = http.bind();
    if (pool) pool->start();
    sweeps.start();

    std::thread listener([&http] { http.listen(); });
    jobs::log_line("serve", "listening on http://" + a.server.host + ":" + std::to_string(port) +
                                " data=" + a.data.string() + " store=" + store.describe() +
                                " workers=" + std::to_string(a.workers) +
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
    if (pool) pool->shutdown();
    sweeps.shutdown();
    reaper.reset();
    jobs::log_line("serve", "stopped");
    if (lock_fd >= 0) ::close(lock_fd);
    return 0;
  } catch (const std::exception& e) {
    jobs::log_line("serve", std::string("fatal: ") + e.what());
    return 1;
  }
}

}  // namespace sphdrop::cli
