// Job-store benchmark: submit latency (p50/p99) and claims per second with concurrent workers,
// on any store (a real PostgreSQL, or SQLite for comparison). With PostgreSQL each worker
// thread has its own store handle (its own connections), as separate worker processes would;
// SQLite belongs to one process, so its threads share the handle, as a server's workers do.
// Each claim is followed by finish: a claim/s figure is the queue's whole cost per job.
//
//   store_bench --store postgresql://...|sqlite:PATH [--jobs 1000] [--workers 4] [--json FILE]
//
// The store must be empty (a fresh database or file). Exits non-zero on a duplicate claim.
#include "jobs/pg_job_store.h"
#include "jobs/sqlite_job_store.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

using namespace sphdrop::jobs;
using Clock = std::chrono::steady_clock;

namespace {

std::unique_ptr<JobStore> open(const std::string& spec) {
  if (spec.rfind("sqlite:", 0) == 0) return std::make_unique<SqliteJobStore>(spec.substr(7));
  PgStoreOptions o;
  o.pool_size = 2;
  return std::make_unique<PgJobStore>(spec, o);
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

NewJob job(int i) {
  char id[17];
  std::snprintf(id, sizeof id, "%016x", 0x100000 + i);
  NewJob j;
  j.id = id;
  j.process_id = "sph-drop";
  // a request of realistic size: the normalised configuration is about 2 kB
  j.config = {{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 2000}}},
              {"padding", std::string(2000, 'x')}};
  j.request = {{"inputs", j.config}, {"tags", json::object()}};
  j.owner = "bench";
  j.particles = 900;
  j.steps = 2000;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec, json_file;
  int jobs = 1000, workers = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--store") spec = value();
    else if (a == "--jobs") jobs = std::atoi(value().c_str());
    else if (a == "--workers") workers = std::atoi(value().c_str());
    else if (a == "--json") json_file = value();
    else {
      std::fprintf(stderr, "usage: store_bench --store SPEC [--jobs N] [--workers N] [--json F]\n");
      return 2;
    }
  }
  if (spec.empty() || jobs < 1 || workers < 1) {
    std::fprintf(stderr, "store_bench: --store is required\n");
    return 2;
  }
  auto store = open(spec);
  if (store->count(CountQuery{}).total() != 0) {
    std::fprintf(stderr, "store_bench: the store is not empty\n");
    return 2;
  }

  // submit latency, one client after the other (with the default queue limit checked)
  std::vector<double> submit_ms;
  SubmitLimits limits;
  limits.max_queued = jobs + 1;
  const auto t_submit = Clock::now();
  for (int i = 0; i < jobs; ++i) {
    const auto t0 = Clock::now();
    if (store->submit(job(i), limits).outcome != SubmitResult::Outcome::Created) {
      std::fprintf(stderr, "store_bench: submit %d refused\n", i);
      return 1;
    }
    submit_ms.push_back(ms_since(t0));
  }
  const double submit_total_s = ms_since(t_submit) / 1000;

  // claims: `workers` threads, own handles, claim + finish until the queue is empty
  const bool shared_handle = spec.rfind("sqlite:", 0) == 0;
  std::vector<std::unique_ptr<JobStore>> handles;
  if (!shared_handle)
    for (int w = 0; w < workers; ++w) handles.push_back(open(spec));
  auto handle = [&](int w) -> JobStore& { return shared_handle ? *store : *handles[w]; };
  std::mutex m;
  std::vector<std::string> claimed;
  std::vector<double> claim_ms;
  std::atomic<bool> go{false};
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w)
    threads.emplace_back([&, w] {
      while (!go) std::this_thread::yield();
      std::vector<std::string> mine;
      std::vector<double> lat;
      for (;;) {
        const auto t0 = Clock::now();
        auto j = handle(w).claim(ClaimRequest{"bench/w" + std::to_string(w), 60000, {"sph-drop"}});
        lat.push_back(ms_since(t0));
        if (!j) break;
        Outcome o;
        o.status = JobStatus::Successful;
        if (!handle(w).finish(lease_of(*j), o)) std::fprintf(stderr, "finish lost %s\n", j->id.c_str());
        mine.push_back(j->id);
      }
      std::lock_guard<std::mutex> lock(m);
      claimed.insert(claimed.end(), mine.begin(), mine.end());
      claim_ms.insert(claim_ms.end(), lat.begin(), lat.end());
    });
  const auto t_claims = Clock::now();
  go = true;
  for (auto& t : threads) t.join();
  const double claims_s = ms_since(t_claims) / 1000;
  const size_t unique = std::set<std::string>(claimed.begin(), claimed.end()).size();
  const auto history = store->claim_history(std::nullopt);
  const long duplicates = static_cast<long>(claimed.size() - unique) +
                          static_cast<long>(history.size()) - static_cast<long>(unique);
  const JobCounts end = store->count(CountQuery{});

  char out[1024];
  std::snprintf(out, sizeof out,
                "{\"store\": \"%s\", \"jobs\": %d, \"workers\": %d,\n"
                " \"submit_ms\": {\"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f}, "
                "\"submits_per_s\": %.0f,\n"
                " \"claims\": %zu, \"unique\": %zu, \"duplicates\": %ld, \"successful\": %ld,\n"
                " \"claims_per_s\": %.0f, \"claim_ms\": {\"p50\": %.3f, \"p99\": %.3f}}\n",
                store->describe().c_str(), jobs, workers, percentile(submit_ms, 0.5),
                percentile(submit_ms, 0.99), percentile(submit_ms, 1.0), jobs / submit_total_s,
                claimed.size(), unique, duplicates, end.successful, jobs / claims_s,
                percentile(claim_ms, 0.5), percentile(claim_ms, 0.99));
  std::fputs(out, stdout);
  if (!json_file.empty()) std::ofstream(json_file) << out;
  return duplicates == 0 && unique == static_cast<size_t>(jobs) && end.successful == jobs ? 0 : 1;
}
