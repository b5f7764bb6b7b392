// SqliteJobStore: durability, ordering, leases, cancel, idempotency, queue depth, recovery.
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <set>
#include <thread>

using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;

namespace {

NewJob make_job(const std::string& id, long particles = 64) {
  NewJob j;
  j.id = id;
  j.process_id = "sph-drop";
  j.request = {{"inputs", {{"time", {{"steps", 100}}}}}, {"tags", json::object()}};
  j.config = {{"time", {{"steps", 100}}}};
  j.tags = {{"study", "unit"}};
  j.particles = particles;
  j.steps = 100;
  return j;
}

std::string hex_id(int i) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016x", i);
  return buf;
}

}  // namespace

TEST_CASE("a submitted job is stored durably and read back whole", "[store]") {
  TempDir dir("store");
  {
    SqliteJobStore store(dir.path() / "jobs.db");
    auto r = store.submit(make_job("00000000000000a1", 81), 0);
    REQUIRE(r.outcome == SubmitResult::Outcome::Created);
    REQUIRE(r.job);
    CHECK(r.job->status == JobStatus::Accepted);
    CHECK(r.job->created > 0);
  }
  SqliteJobStore reopened(dir.path() / "jobs.db");  // a new process would see the same
  auto j = reopened.get("00000000000000a1");
  REQUIRE(j);
  CHECK(j->process_id == "sph-drop");
  CHECK(j->particles == 81);
  CHECK(j->steps == 100);
  CHECK(j->tags["study"] == "unit");
  CHECK(j->request["inputs"]["time"]["steps"] == 100);
  CHECK(j->config["time"]["steps"] == 100);
  CHECK(!j->started);
  CHECK(j->attempts == 0);
  CHECK_FALSE(reopened.get("00000000000000ff"));
}

TEST_CASE("listing is newest first with a stable cursor and a status filter", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  for (int i = 1; i <= 7; ++i) REQUIRE(store.submit(make_job(hex_id(i)), 0).job);
  REQUIRE(store.claim("w", 60000)->id == hex_id(1));  // oldest first for workers

  ListQuery q;
  q.limit = 3;
  std::vector<std::string> seen;
  for (int page = 0; page < 5; ++page) {
    auto p = store.list(q);
    for (auto& j : p.jobs) seen.push_back(j.id);
    if (!p.next_before) break;
    q.before_seq = p.next_before;
    // a job submitted while paging does not shift the pages already handed out
    if (page == 0) REQUIRE(store.submit(make_job(hex_id(100)), 0).job);
  }
  REQUIRE(seen == std::vector<std::string>{hex_id(7), hex_id(6), hex_id(5), hex_id(4), hex_id(3),
                                           hex_id(2), hex_id(1)});
  ListQuery running;
  running.statuses = {JobStatus::Running};
  auto r = store.list(running);
  REQUIRE(r.jobs.size() == 1);
  CHECK(r.jobs[0].id == hex_id(1));
  CHECK_FALSE(r.next_before);
  ListQuery other;
  other.process_id = "something-else";
  CHECK(store.list(other).jobs.empty());
}

TEST_CASE("claim hands out each job once, heartbeat keeps the lease, finish ends it", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  CHECK_FALSE(store.claim("w1", 1000));
  REQUIRE(store.submit(make_job("00000000000000b1"), 0).job);
  auto c = store.claim("w1", 60000);
  REQUIRE(c);
  CHECK(c->status == JobStatus::Running);
  CHECK(c->attempts == 1);
  CHECK(c->worker == "w1");
  CHECK(c->started);
  CHECK_FALSE(store.claim("w2", 60000));

  ProgressUpdate u;
  u.progress = 42;
  u.message = "step 42 of 100";
  u.sim = {{"step", 42}};
  u.eta_seconds = 3.5;
  u.wall_seconds = 1.25;
  auto lease = store.heartbeat(c->id, "w1", 60000, u);
  CHECK(lease.held);
  CHECK_FALSE(lease.cancel_requested);
  CHECK_FALSE(store.heartbeat(c->id, "w2", 60000, u).held);  // not the holder
  auto j = store.get(c->id);
  CHECK(j->progress == 42);
  CHECK(j->sim["step"] == 42);
  CHECK(j->message == "step 42 of 100");
  CHECK(*j->eta_seconds == Approx(3.5));

  Outcome o;
  o.status = JobStatus::Failed;
  o.message = "failed: blow-up";
  o.failure_kind = "numerical";
  o.failure_reason = "h collapsed";
  o.wall_seconds = 2;
  CHECK_FALSE(store.finish(c->id, "w2", o));
  REQUIRE(store.finish(c->id, "w1", o));
  CHECK_FALSE(store.finish(c->id, "w1", o));  // only once
  j = store.get(c->id);
  CHECK(j->status == JobStatus::Failed);
  CHECK(j->failure_kind == "numerical");
  CHECK(j->failure_reason == "h collapsed");
  CHECK(j->finished);
  CHECK(j->sim["step"] == 42);  // kept when the outcome carries none
  CHECK_FALSE(store.heartbeat(c->id, "w1", 60000, u).held);
}

TEST_CASE("cancel dismisses a queued job at once and flags a running one", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  REQUIRE(store.submit(make_job("00000000000000c1"), 0).job);
  REQUIRE(store.submit(make_job("00000000000000c2"), 0).job);
  auto running = store.claim("w", 60000);
  REQUIRE(running->id == "00000000000000c1");

  auto queued = store.request_cancel("00000000000000c2");
  CHECK(queued->status == JobStatus::Dismissed);
  CHECK(queued->finished);
  CHECK(store.request_cancel("00000000000000c2")->status == JobStatus::Dismissed);  // idempotent

  auto r = store.request_cancel("00000000000000c1");
  CHECK(r->status == JobStatus::Running);
  CHECK(r->cancel_requested);
  CHECK(r->message == "cancelling");
  CHECK(store.heartbeat(r->id, "w", 60000, ProgressUpdate{}).cancel_requested);
  CHECK_FALSE(store.request_cancel("00000000000000ff"));

  Outcome done;
  done.status = JobStatus::Successful;
  REQUIRE(store.submit(make_job("00000000000000c3"), 0).job);
  auto c3 = store.claim("w", 60000);
  REQUIRE(store.finish(c3->id, "w", done));
  CHECK(store.request_cancel(c3->id)->status == JobStatus::Successful);  // final: unchanged
}

TEST_CASE("an idempotency key returns the original job or a conflict, never a second job",
          "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  auto a = make_job("00000000000000d1");
  a.idempotency = NewJob::Key{"token-1", "key-1", "hash-a"};
  REQUIRE(store.submit(a, 0).outcome == SubmitResult::Outcome::Created);

  auto again = make_job("00000000000000d2");
  again.idempotency = NewJob::Key{"token-1", "key-1", "hash-a"};
  auto r = store.submit(again, 0);
  CHECK(r.outcome == SubmitResult::Outcome::Replayed);
  REQUIRE(r.job);
  CHECK(r.job->id == "00000000000000d1");
  CHECK_FALSE(store.get("00000000000000d2"));

  auto different = make_job("00000000000000d3");
  different.idempotency = NewJob::Key{"token-1", "key-1", "hash-b"};
  CHECK(store.submit(different, 0).outcome == SubmitResult::Outcome::KeyConflict);
  CHECK_FALSE(store.get("00000000000000d3"));

  auto other_principal = make_job("00000000000000d4");
  other_principal.idempotency = NewJob::Key{"token-2", "key-1", "hash-b"};
  CHECK(store.submit(other_principal, 0).outcome == SubmitResult::Outcome::Created);

  // keys expire after the retention period
  store.set_key_retention(-1000);
  auto later = make_job("00000000000000d5");
  later.idempotency = NewJob::Key{"token-1", "key-1", "hash-c"};
  CHECK(store.submit(later, 0).outcome == SubmitResult::Outcome::Created);
}

TEST_CASE("the queue-depth limit counts accepted jobs only", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  REQUIRE(store.submit(make_job("00000000000000e1"), 2).outcome == SubmitResult::Outcome::Created);
  REQUIRE(store.submit(make_job("00000000000000e2"), 2).outcome == SubmitResult::Outcome::Created);
  CHECK(store.submit(make_job("00000000000000e3"), 2).outcome == SubmitResult::Outcome::QueueFull);
  CHECK_FALSE(store.get("00000000000000e3"));
  REQUIRE(store.claim("w", 60000));
  CHECK(store.submit(make_job("00000000000000e3"), 2).outcome == SubmitResult::Outcome::Created);
  auto c = store.counts();
  CHECK(c.accepted == 2);
  CHECK(c.running == 1);
}

TEST_CASE("running jobs of a dead process or an expired lease go back to the queue", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  for (int i = 1; i <= 3; ++i) REQUIRE(store.submit(make_job(hex_id(i)), 0).job);
  auto a = store.claim("w", 60000);
  auto b = store.claim("w", -1);  // a lease that has already run out
  auto c = store.claim("w", 60000);
  REQUIRE((a && b && c));
  store.request_cancel(c->id);  // cancel pending when its process died

  CHECK(store.requeue_expired(now_ms()) == 1);
  CHECK(store.get(b->id)->status == JobStatus::Accepted);
  CHECK(store.get(a->id)->status == JobStatus::Running);

  CHECK(store.requeue_all_running("re-queued at start-up") == 2);
  auto ra = store.get(a->id);
  CHECK(ra->status == JobStatus::Accepted);
  CHECK(ra->message == "re-queued at start-up");
  CHECK(ra->attempts == 1);
  CHECK(ra->started);  // the first start is kept
  CHECK(store.get(c->id)->status == JobStatus::Dismissed);

  auto again = store.claim("w2", 60000);
  REQUIRE(again);
  CHECK(again->attempts == 2);  // the worker resumes from the checkpoint
  CHECK(store.release(again->id, "w2", "interrupted by server shutdown", 7.5));
  CHECK(store.get(again->id)->status == JobStatus::Accepted);
  CHECK(store.get(again->id)->wall_seconds == Approx(7.5));
  CHECK_FALSE(store.release(again->id, "w2", "twice", 0));
}

TEST_CASE("concurrent workers never claim the same job", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  const int n = 40;
  for (int i = 0; i < n; ++i) REQUIRE(store.submit(make_job(hex_id(i + 1)), 0).job);
  std::mutex m;
  std::vector<std::string> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      while (auto j = store.claim("w" + std::to_string(t), 60000)) {
        std::lock_guard<std::mutex> lock(m);
        claimed.push_back(j->id);
      }
    });
  // readers poll at the same time
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    while (!stop) (void)store.list(ListQuery{});
  });
  for (auto& t : threads) t.join();
  stop = true;
  reader.join();
  REQUIRE(claimed.size() == static_cast<size_t>(n));
  CHECK(std::set<std::string>(claimed.begin(), claimed.end()).size() == static_cast<size_t>(n));
}
