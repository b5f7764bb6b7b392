// `sphdrop worker --store postgresql://... --data DIR [--threads N] [--max-jobs K]`: a worker
// node without HTTP. It claims jobs from the shared store, runs them in DIR/jobs/<jobID>/ (a
// volume that every node mounts, so that a job one worker started can be resumed by another
// from its checkpoint), and renews its leases. SIGTERM/SIGINT: running jobs stop at a
// checkpoint and go back to the queue, exit 0. --max-jobs K: exit after K jobs (pilots).
#include "app/commands.h"
#include "app/node_roles.h"
#include "jobs/artifacts.h"
#include "jobs/job_service.h"
#include "jobs/log.h"
#include "jobs/pg_connection.h"
#include "jobs/worker_pool.h"
#include "render/frame_sink.h"

#include <signal.h>

#include <csignal>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace sphdrop::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* kWorkerHelp =
    "usage: sphdrop worker --store postgresql://user@host/db --data DIR [--threads N]\n"
    "                      [--workers N] [--max-jobs K] [options]\n\n"
    "Runs simulations from a shared job store (PostgreSQL), without HTTP: claims accepted\n"
    "jobs, runs each in DIR/jobs/<jobID>/ and renews its lease while it runs. DIR must be the\n"
    "volume that the API nodes (sphdrop serve --store ... --data DIR) serve from. A job whose\n"
    "worker died is re-queued after its lease and resumed from its checkpoint by any worker.\n"
    "SIGTERM/SIGINT: running jobs stop at a checkpoint and go back to the queue; exit 0.\n\n"
    "  --store URL              postgresql://user@host:port/db (or $SPHDROP_STORE); the\n"
    "                           password from ~/.pgpass or $PGPASSWORD\n"
    "  --data DIR               the shared data directory (jobs in DIR/jobs/)\n"
    "  --threads N              OpenMP threads per simulation (default cores / workers)\n"
    "  --workers N              simulations at once (default 1)\n"
    "  --max-jobs K             exit 0 after K jobs (e.g. 1 per batch-scheduler task)\n"
    "  --idle-exit-seconds S    exit 0 after S s without a job to run (default: never)\n"
    "  --lease-seconds S        lease length: a worker silent this long loses its job to\n"
    "                           another (default 30)\n"
    "  --max-wall-seconds S     wall time per job; then failed, kind timeout (default 21600)\n"
    "  --max-job-bytes N        disk quota of one job's folder; then failed, kind resource\n"
    "                           (default 2147483648, as serve's --max-job-bytes)\n"
    "  --store-wait S           wait up to S s for PostgreSQL at start (default 60)\n"
    "  --health-file F          rewritten every 5 s while the store answers (health checks)\n";

struct Args {
  std::string store;
  fs::path data, health_file;
  int threads = 0, workers = 1;
  long max_jobs = 0;
  double idle_exit = 0, lease_seconds = 30, max_wall_seconds = 6 * 3600.0, store_wait = 60;
  double max_job_bytes = jobs::Limits{}.max_job_bytes;
};

double to_seconds(const std::string& name, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !(x >= lo && x <= hi))
    throw std::runtime_error(name + " must be a number in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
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
      std::fputs(kWorkerHelp, stdout);
      return false;
    } else if (arg == "--store") {
      a.store = value();
    } else if (arg == "--data") {
      a.data = value();
    } else if (arg == "--threads") {
      a.threads = static_cast<int>(to_integer(arg, value(), 1, 1024));
    } else if (arg == "--workers") {
      a.workers = static_cast<int>(to_integer(arg, value(), 1, 256));
    } else if (arg == "--max-jobs") {
      a.max_jobs = to_integer(arg, value(), 1, 1'000'000'000);
    } else if (arg == "--idle-exit-seconds") {
      a.idle_exit = to_seconds(arg, value(), 1, 1e9);
    } else if (arg == "--lease-seconds") {
      a.lease_seconds = to_seconds(arg, value(), 2, 3600);
    } else if (arg == "--max-wall-seconds") {
      a.max_wall_seconds = to_seconds(arg, value(), 1, 1e9);
    } else if (arg == "--max-job-bytes") {
      a.max_job_bytes = to_seconds(arg, value(), 1 << 16, 1e15);
    } else if (arg == "--store-wait") {
      a.store_wait = to_seconds(arg, value(), 0, 86400);
    } else if (arg == "--health-file") {
      a.health_file = value();
    } else {
      throw std::runtime_error("unknown option " + arg + " (see sphdrop worker --help)");
    }
  }
  if (a.data.empty()) throw std::runtime_error("missing --data DIR (see --help)");
  return true;
}

void write_health(const fs::path& file, const std::string& node, int busy) {
  const fs::path tmp = file.string() + ".tmp";
  std::ofstream(tmp) << "{\"node\": \"" << node << "\", \"busy\": " << busy
                     << ", \"time\": \"" << jobs::format_time(jobs::now_ms()) << "\"}\n";
  std::error_code ec;
  fs::rename(tmp, file, ec);
}

}  // namespace

int cmd_worker(int argc, char** argv) {
  Args a;
  try {
    if (!parse(argc, argv, a)) return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop worker: %s\n", e.what());
    return 2;
  }
  if (a.store.empty())
    if (const char* env = std::getenv("SPHDROP_STORE")) a.store = env;
  if (!jobs::pg::is_postgres_uri(a.store)) {
    std::fprintf(stderr, "sphdrop worker: --store must name a shared store (postgresql://...); "
                         "with SQLite, `sphdrop serve --workers N` runs the workers\n");
    return 2;
  }
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    OpenedStore opened = open_store(a.store, a.data, 2 + a.workers, a.store_wait);
    jobs::JobStore& store = *opened.store;
    fs::create_directories(a.data / "jobs");
    jobs::ArtifactStore artifacts(a.data / "jobs");
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

    jobs::WorkerOptions wo;
    wo.workers = a.workers;
    wo.threads_per_job = a.threads > 0 ? a.threads : std::max(1, hw / a.workers);
    wo.max_wall_seconds = a.max_wall_seconds;
    wo.max_job_bytes = static_cast<std::uintmax_t>(a.max_job_bytes);
    wo.node = node_name();
    wo.lease_ms = static_cast<jobs::Millis>(a.lease_seconds * 1000);
    wo.reap_every_ms = std::min<jobs::Millis>(5000, wo.lease_ms / 4);
    wo.max_jobs = a.max_jobs;
    jobs::WorkerPool pool(store, artifacts, jobs::default_runner(),
                          [](const RunConfig& c) { return sphdrop::render::make_frame_sink(c); }, wo);
    store.set_submit_listener([&pool] { pool.wake(); });
    pool.start();
    jobs::log_line("worker", "node " + wo.node + " store=" + store.describe() + " data=" +
                                 a.data.string() + " workers=" + std::to_string(a.workers) +
                                 " threads/job=" + std::to_string(wo.threads_per_job) +
                                 " lease=" + std::to_string(wo.lease_ms) + "ms" +
                                 (a.max_jobs ? " max-jobs=" + std::to_string(a.max_jobs) : ""));

    auto last_busy = Clock::now();
    auto last_health = Clock::now() - std::chrono::hours(1);
    const timespec tick{0, 200'000'000};
    for (;;) {
      const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
      if (sig == SIGTERM || sig == SIGINT) {
        jobs::log_line("worker", std::string(sig == SIGTERM ? "SIGTERM" : "SIGINT") +
                                     ": running jobs checkpoint and go back to the queue");
        break;
      }
      if (pool.exhausted()) {
        jobs::log_line("worker", std::to_string(a.max_jobs) + " job(s) done (--max-jobs)");
        break;
      }
      if (pool.busy() > 0) last_busy = Clock::now();
      if (a.idle_exit > 0 &&
          std::chrono::duration<double>(Clock::now() - last_busy).count() > a.idle_exit) {
        jobs::log_line("worker", "idle for " + std::to_string(a.idle_exit) + " s: exiting");
        break;
      }
      if (!a.health_file.empty() && Clock::now() - last_health > std::chrono::seconds(5)) {
        last_health = Clock::now();
        try {
          (void)store.counts();
          write_health(a.health_file, wo.node, pool.busy());
        } catch (const std::exception&) {
          // stale health file: the container reports unhealthy while the store is away
        }
      }
    }
    pool.shutdown();
    jobs::log_line("worker", "stopped");
    return 0;
  } catch (const std::exception& e) {
    jobs::log_line("worker", std::string("fatal: ") + e.what());
    return 1;
  }
}

}  // namespace sphdrop::cli
