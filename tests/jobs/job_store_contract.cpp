// The JobStore contract (jobs/job_store.h), one list of cases run against every store factory
// in store_factories.h: atomic submit, idempotency, limits and quotas, claim exactly once under
// concurrency, leases and their expiry, fencing by attempt, cancel, owners and viewers,
// tombstones, retention, counts and queue positions, sweeps, claim history.
#include "eventually.h"
#include "store_factories.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

using namespace sphdrop::jobs;
using namespace sphdrop::testing;

#define SPHDROP_STORE_FACTORIES SqliteStore, PgStore

namespace {

NewJob make_job(const std::string& id, const std::string& owner = "anonymous",
                const std::string& process = "sph-drop") {
  NewJob j;
  j.id = id;
  j.process_id = process;
  j.request = {{"inputs", {{"time", {{"steps", 100}}}}}, {"tags", json::object()}};
  j.config = {{"time", {{"steps", 100}}}};
  j.tags = {{"study", "unit"}};
  j.owner = owner;
  j.particles = 64;
  j.steps = 100;
  return j;
}

std::string hex_id(int i) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016x", i);
  return buf;
}

const Viewer kAll = Viewer::all();
const SubmitLimits kNoLimits{};

ClaimRequest claim_as(const std::string& worker, Millis lease_ms = 60'000,
                      std::vector<std::string> processes = {}) {
  return ClaimRequest{worker, lease_ms, std::move(processes)};
}

Outcome ending(JobStatus status, const std::string& message = "done") {
  Outcome o;
  o.status = status;
  o.message = message;
  return o;
}

std::vector<std::string> ids_of(const ListPage& page) {
  std::vector<std::string> out;
  for (const auto& j : page.jobs) out.push_back(j.id);
  return out;
}

void pause_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

/// No job ever had two claims standing at once, attempts count 1, 2, ... without gaps, and every
/// ended claim ended before the next one began.
void check_claim_history(JobStore& store) {
  std::map<std::string, std::vector<ClaimRecord>> by_job;
  for (auto& c : store.claim_history(std::nullopt)) by_job[c.job_id].push_back(c);
  for (auto& [id, claims] : by_job) {
    INFO("job " << id);
    std::sort(claims.begin(), claims.end(),
              [](const ClaimRecord& a, const ClaimRecord& b) { return a.attempt < b.attempt; });
    for (size_t i = 0; i < claims.size(); ++i) {
      CHECK(claims[i].attempt == static_cast<int>(i) + 1);
      if (i + 1 < claims.size()) {
        REQUIRE(claims[i].ended);
        CHECK(*claims[i].ended <= claims[i + 1].claimed);
        CHECK_FALSE(claims[i].how.empty());
      }
    }
  }
}

}  // namespace

// --- submission ------------------------------------------------------------------------------

TEMPLATE_TEST_CASE("a submitted job is stored durably and read back whole", "[store][contract]",
                   SPHDROP_STORE_FACTORIES) {
  TestType factory;
  {
    auto store = factory.open();
    auto r = store->submit(make_job("00000000000000a1", "alice"), kNoLimits);
    REQUIRE(r.outcome == SubmitResult::Outcome::Created);
    REQUIRE(r.job);
    CHECK(r.job->status == JobStatus::Accepted);
    CHECK(r.job->created > 0);
    CHECK(r.job->owner == "alice");
  }
  auto reopened = factory.open();  // a new process sees the same
  auto j = reopened->get("00000000000000a1", kAll);
  REQUIRE(j);
  CHECK(j->process_id == "sph-drop");
  CHECK(j->particles == 64);
  CHECK(j->steps == 100);
  CHECK(j->tags["study"] == "unit");
  CHECK(j->request["inputs"]["time"]["steps"] == 100);
  CHECK(j->config["time"]["steps"] == 100);
  CHECK(j->owner == "alice");
  CHECK_FALSE(j->sweep_id);
  CHECK_FALSE(j->started);
  CHECK(j->attempts == 0);
  CHECK_FALSE(reopened->get("00000000000000ff", kAll));
  CHECK(reopened->describe().rfind(TestType::kName, 0) == 0);
}

TEMPLATE_TEST_CASE("an idempotency key returns the original job or a conflict, never a second job",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  auto a = make_job("00000000000000d1", "token-1");
  a.idempotency = NewJob::Key{"token-1", "key-1", "hash-a"};
  REQUIRE(store->submit(a, kNoLimits).outcome == SubmitResult::Outcome::Created);

  auto again = make_job("00000000000000d2", "token-1");
  again.idempotency = NewJob::Key{"token-1", "key-1", "hash-a"};
  auto r = store->submit(again, kNoLimits);
  CHECK(r.outcome == SubmitResult::Outcome::Replayed);
  REQUIRE(r.job);
  CHECK(r.job->id == "00000000000000d1");
  CHECK_FALSE(store->get("00000000000000d2", kAll));

  auto different = make_job("00000000000000d3", "token-1");
  different.idempotency = NewJob::Key{"token-1", "key-1", "hash-b"};
  CHECK(store->submit(different, kNoLimits).outcome == SubmitResult::Outcome::KeyConflict);
  CHECK_FALSE(store->get("00000000000000d3", kAll));

  auto other_principal = make_job("00000000000000d4", "token-2");
  other_principal.idempotency = NewJob::Key{"token-2", "key-1", "hash-b"};
  CHECK(store->submit(other_principal, kNoLimits).outcome == SubmitResult::Outcome::Created);
}

TEMPLATE_TEST_CASE("one idempotency key submitted at once from two processes makes one job",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto first = factory.open();
  auto second = factory.open();
  std::atomic<int> created{0}, replayed{0}, other{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t)
    threads.emplace_back([&, t] {
      auto j = make_job(hex_id(0x100 + t), "token-1");
      j.idempotency = NewJob::Key{"token-1", "same-key", "hash"};
      auto r = (t % 2 ? *first : *second).submit(j, kNoLimits);
      if (r.outcome == SubmitResult::Outcome::Created) ++created;
      else if (r.outcome == SubmitResult::Outcome::Replayed && r.job) ++replayed;
      else ++other;
    });
  for (auto& t : threads) t.join();
  CHECK(created == 1);
  CHECK(replayed == 5);
  CHECK(other == 0);
  CHECK(first->list(ListQuery{kAll}).jobs.size() == 1);
}

TEMPLATE_TEST_CASE("the queue-depth limit counts accepted jobs only; owner quotas refuse alike",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  SubmitLimits two{2, 0, 0};
  REQUIRE(store->submit(make_job("00000000000000e1"), two).outcome == SubmitResult::Outcome::Created);
  REQUIRE(store->submit(make_job("00000000000000e2"), two).outcome == SubmitResult::Outcome::Created);
  CHECK(store->submit(make_job("00000000000000e3"), two).outcome == SubmitResult::Outcome::QueueFull);
  CHECK_FALSE(store->get("00000000000000e3", kAll));
  REQUIRE(store->claim(claim_as("w")));
  CHECK(store->submit(make_job("00000000000000e3"), two).outcome == SubmitResult::Outcome::Created);
  auto c = store->counts();
  CHECK(c.accepted == 2);
  CHECK(c.running == 1);

  // alice: 1 running + 2 accepted now (e1 running, e2 and e3 accepted are "anonymous": add hers)
  REQUIRE(store->submit(make_job("00000000000000f1", "alice"), kNoLimits).job);
  REQUIRE(store->submit(make_job("00000000000000f2", "alice"), kNoLimits).job);
  SubmitLimits queued{0, 2, 0};
  CHECK(store->submit(make_job("00000000000000f3", "alice"), queued).outcome ==
        SubmitResult::Outcome::OwnerQueuedQuota);
  CHECK(store->submit(make_job("00000000000000b1", "bob"), queued).outcome ==
        SubmitResult::Outcome::Created);  // another owner's quota is separate
  SubmitLimits active{0, 0, 2};
  CHECK(store->submit(make_job("00000000000000f3", "alice"), active).outcome ==
        SubmitResult::Outcome::OwnerActiveQuota);
  CHECK_FALSE(store->get("00000000000000f3", kAll));
  const auto alice = store->count(CountQuery{std::string("alice"), std::nullopt, false});
  CHECK(alice.accepted == 2);
  CHECK(alice.total() == 2);
}

TEMPLATE_TEST_CASE("the submit listener hears every committed submission and nothing else",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  auto other_node = factory.open();
  std::atomic<int> here{0}, there{0};
  store->set_submit_listener([&] { ++here; });
  other_node->set_submit_listener([&] { ++there; });
  pause_ms(100);  // a shared store's listener connection is up
  REQUIRE(store->submit(make_job(hex_id(1)), kNoLimits).job);
  CHECK(eventually([&] { return here.load() >= 1; }, 5));
  if (TestType::kShared) CHECK(eventually([&] { return there.load() >= 1; }, 5));
  const int before = here.load();
  CHECK(store->submit(make_job(hex_id(2)), SubmitLimits{1, 0, 0}).outcome ==
        SubmitResult::Outcome::QueueFull);
  pause_ms(200);
  CHECK(here.load() == before);
}

// --- reads -----------------------------------------------------------------------------------

TEMPLATE_TEST_CASE("listing is newest first with a stable cursor and filters", "[store][contract]",
                   SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  for (int i = 1; i <= 7; ++i) REQUIRE(store->submit(make_job(hex_id(i)), kNoLimits).job);
  REQUIRE(store->claim(claim_as("w"))->id == hex_id(1));  // oldest first for workers

  ListQuery q{kAll};
  q.limit = 3;
  std::vector<std::string> seen;
  for (int page = 0; page < 5; ++page) {
    auto p = store->list(q);
    for (auto& j : p.jobs) seen.push_back(j.id);
    if (!p.next_before) break;
    q.before_seq = p.next_before;
    // a job submitted while paging does not shift the pages already handed out
    if (page == 0) REQUIRE(store->submit(make_job(hex_id(100)), kNoLimits).job);
  }
  REQUIRE(seen == std::vector<std::string>{hex_id(7), hex_id(6), hex_id(5), hex_id(4), hex_id(3),
                                           hex_id(2), hex_id(1)});
  ListQuery running{kAll};
  running.statuses = {JobStatus::Running};
  auto r = store->list(running);
  REQUIRE(r.jobs.size() == 1);
  CHECK(r.jobs[0].id == hex_id(1));
  CHECK_FALSE(r.next_before);
  ListQuery other{kAll};
  other.process_id = "something-else";
  CHECK(store->list(other).jobs.empty());

  // created bounds are inclusive
  const auto j3 = store->get(hex_id(3), kAll);
  ListQuery created{kAll};
  created.created_after = j3->created;
  created.created_before = j3->created;
  const auto same_ms = ids_of(store->list(created));
  CHECK(std::find(same_ms.begin(), same_ms.end(), hex_id(3)) != same_ms.end());
  created.created_after = j3->created + 60'000;
  created.created_before = std::nullopt;
  CHECK(store->list(created).jobs.empty());
}

TEMPLATE_TEST_CASE("duration bounds select by run time and leave out jobs that never started",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job(hex_id(1)), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(2)), kNoLimits).job);  // stays accepted
  auto c = store->claim(claim_as("w"));
  pause_ms(300);
  REQUIRE(store->finish(lease_of(*c), ending(JobStatus::Successful)));
  ListQuery longer{kAll};
  longer.min_duration_seconds = 0.2;
  CHECK(ids_of(store->list(longer)) == std::vector<std::string>{hex_id(1)});
  ListQuery shorter{kAll};
  shorter.max_duration_seconds = 0.1;
  CHECK(store->list(shorter).jobs.empty());
  shorter.max_duration_seconds = 3600;
  CHECK(ids_of(store->list(shorter)) == std::vector<std::string>{hex_id(1)});
}

TEMPLATE_TEST_CASE("queue positions count the claimable jobs of the same process ahead",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job(hex_id(1), "alice"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(2), "bob", "other-process"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(3), "bob"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(4), "alice"), kNoLimits).job);
  CHECK(store->queue_position(hex_id(1), kAll) == 1L);
  CHECK(store->queue_position(hex_id(2), kAll) == 1L);
  CHECK(store->queue_position(hex_id(3), kAll) == 2L);
  CHECK(store->queue_position(hex_id(4), Viewer::of("alice")) == 3L);
  CHECK_FALSE(store->queue_position(hex_id(4), Viewer::of("bob")));  // not bob's
  REQUIRE(store->claim(claim_as("w", 60'000, {"sph-drop"}))->id == hex_id(1));
  CHECK_FALSE(store->queue_position(hex_id(1), kAll));  // running
  CHECK(store->queue_position(hex_id(4), kAll) == 2L);
  CHECK_FALSE(store->queue_position("00000000000000ff", kAll));
}

// --- workers ---------------------------------------------------------------------------------

TEMPLATE_TEST_CASE("claim hands out each job once, heartbeat keeps the lease, finish ends it",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  CHECK_FALSE(store->claim(claim_as("w1", 1000)));
  REQUIRE(store->submit(make_job("00000000000000b1"), kNoLimits).job);
  auto c = store->claim(claim_as("w1"));
  REQUIRE(c);
  CHECK(c->status == JobStatus::Running);
  CHECK(c->attempts == 1);
  CHECK(c->worker == "w1");
  CHECK(c->started);
  CHECK(c->lease_until);
  CHECK_FALSE(store->claim(claim_as("w2")));
  const Lease lease = lease_of(*c);
  CHECK(lease.job_id == c->id);
  CHECK(lease.attempt == 1);

  ProgressUpdate u;
  u.progress = 42;
  u.message = "step 42 of 100";
  u.sim = {{"step", 42}};
  u.eta_seconds = 3.5;
  u.wall_seconds = 1.25;
  auto state = store->heartbeat(lease, 60000, u);
  CHECK(state.held);
  CHECK_FALSE(state.cancel_requested);
  CHECK_FALSE(store->heartbeat(Lease{c->id, "w2", 1}, 60000, u).held);  // not the holder
  auto j = store->get(c->id, kAll);
  CHECK(j->progress == 42);
  CHECK(j->sim["step"] == 42);
  CHECK(j->message == "step 42 of 100");
  CHECK(*j->eta_seconds == Approx(3.5));
  CHECK(j->wall_seconds == Approx(1.25));

  Outcome o = ending(JobStatus::Failed, "failed: blow-up");
  o.failure_kind = "numerical";
  o.failure_reason = "h collapsed";
  o.wall_seconds = 2;
  CHECK_FALSE(store->finish(Lease{c->id, "w2", 1}, o));
  REQUIRE(store->finish(lease, o));
  CHECK_FALSE(store->finish(lease, o));  // only once
  j = store->get(c->id, kAll);
  CHECK(j->status == JobStatus::Failed);
  CHECK(j->failure_kind == "numerical");
  CHECK(j->failure_reason == "h collapsed");
  CHECK(j->finished);
  CHECK(j->sim["step"] == 42);  // kept when the outcome carries none
  CHECK(j->wall_seconds == Approx(2));
  CHECK_FALSE(store->heartbeat(lease, 60000, u).held);

  auto history = store->claim_history(c->id);
  REQUIRE(history.size() == 1);
  CHECK(history[0].worker == "w1");
  CHECK(history[0].attempt == 1);
  CHECK(history[0].how == "failed");
  REQUIRE(history[0].ended);
  CHECK(*history[0].ended >= history[0].claimed);
}

TEMPLATE_TEST_CASE("claim takes only the processes asked for", "[store][contract]",
                   SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job(hex_id(1), "anonymous", "other"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(2)), kNoLimits).job);
  CHECK(store->claim(claim_as("w", 60'000, {"sph-drop"}))->id == hex_id(2));
  CHECK_FALSE(store->claim(claim_as("w", 60'000, {"sph-drop"})));
  CHECK(store->claim(claim_as("w", 60'000, {"sph-drop", "other"}))->id == hex_id(1));
}

TEMPLATE_TEST_CASE("a reaped holder can never heartbeat, finish or release the job again",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job(hex_id(1)), kNoLimits).job);
  auto first = store->claim(claim_as("node-a/w0", -1));  // a lease that has already run out
  REQUIRE(first);
  CHECK(store->requeue_expired() == 1);
  auto second = store->claim(claim_as("node-a/w0"));  // the same worker name claims it again
  REQUIRE(second);
  CHECK(second->attempts == 2);
  const Lease stale = lease_of(*first), current = lease_of(*second);
  CHECK(stale.worker == current.worker);

  ProgressUpdate u;
  u.progress = 99;
  u.message = "stale";
  CHECK_FALSE(store->heartbeat(stale, 60000, u).held);
  CHECK_FALSE(store->finish(stale, ending(JobStatus::Successful)));
  CHECK_FALSE(store->release(stale, "stale release", 1));
  auto j = store->get(hex_id(1), kAll);
  CHECK(j->status == JobStatus::Running);
  CHECK(j->progress != 99);
  CHECK(j->message != "stale");
  CHECK(store->heartbeat(current, 60000, u).held);
  CHECK(store->finish(current, ending(JobStatus::Successful)));

  auto history = store->claim_history(hex_id(1));
  REQUIRE(history.size() == 2);
  CHECK(history[0].how == "expired");
  CHECK(history[1].how == "successful");
  check_claim_history(*store);
}

TEMPLATE_TEST_CASE("running jobs of a dead process or an expired lease go back to the queue",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  for (int i = 1; i <= 3; ++i) REQUIRE(store->submit(make_job(hex_id(i)), kNoLimits).job);
  auto a = store->claim(claim_as("w"));
  auto b = store->claim(claim_as("w", -1));
  auto c = store->claim(claim_as("w"));
  REQUIRE((a && b && c));
  store->request_cancel(c->id, kAll);  // cancel pending when its process died

  CHECK(store->requeue_expired() == 1);
  CHECK(store->get(b->id, kAll)->status == JobStatus::Accepted);
  CHECK(store->get(b->id, kAll)->message.find("re-queued") != std::string::npos);
  CHECK(store->get(a->id, kAll)->status == JobStatus::Running);
  CHECK(store->requeue_expired() == 0);

  CHECK(store->requeue_all_running("re-queued at start-up") == 2);
  auto ra = store->get(a->id, kAll);
  CHECK(ra->status == JobStatus::Accepted);
  CHECK(ra->message == "re-queued at start-up");
  CHECK(ra->attempts == 1);
  CHECK(ra->started);  // the first start is kept
  CHECK_FALSE(ra->worker);
  CHECK(store->get(c->id, kAll)->status == JobStatus::Dismissed);

  auto again = store->claim(claim_as("w2"));
  REQUIRE(again);
  CHECK(again->id == a->id);
  CHECK(again->attempts == 2);  // the worker resumes from the checkpoint
  CHECK(again->message == "resuming from checkpoint");
  CHECK(store->release(lease_of(*again), "interrupted by server shutdown", 7.5));
  CHECK(store->get(again->id, kAll)->status == JobStatus::Accepted);
  CHECK(store->get(again->id, kAll)->wall_seconds == Approx(7.5));
  CHECK_FALSE(store->release(lease_of(*again), "twice", 0));

  const auto history = store->claim_history(a->id);
  REQUIRE(history.size() == 2);
  CHECK(history[0].how == "requeued");
  CHECK(history[1].how == "released");
  check_claim_history(*store);
}

TEMPLATE_TEST_CASE("concurrent workers in two processes never claim the same job",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto first = factory.open();
  auto second = factory.open();
  const int n = 60;
  for (int i = 0; i < n; ++i) REQUIRE(first->submit(make_job(hex_id(i + 1)), kNoLimits).job);
  std::mutex m;
  std::vector<std::string> claimed;
  std::atomic<int> lost_finishes{0};  // checked after the join (Catch2 asserts on one thread)
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      JobStore& store = t % 2 ? *first : *second;
      const std::string worker = "w" + std::to_string(t);
      while (auto j = store.claim(claim_as(worker))) {
        {
          std::lock_guard<std::mutex> lock(m);
          claimed.push_back(j->id);
        }
        if (!store.finish(lease_of(*j), ending(JobStatus::Successful))) ++lost_finishes;
      }
    });
  // readers poll at the same time
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    while (!stop) (void)first->list(ListQuery{kAll});
  });
  for (auto& t : threads) t.join();
  stop = true;
  reader.join();
  CHECK(lost_finishes == 0);
  REQUIRE(claimed.size() == static_cast<size_t>(n));
  CHECK(std::set<std::string>(claimed.begin(), claimed.end()).size() == static_cast<size_t>(n));
  CHECK(first->count(CountQuery{}).successful == n);
  CHECK(first->claim_history(std::nullopt).size() == static_cast<size_t>(n));
  check_claim_history(*first);
}

// --- cancel, owners, removal, retention ------------------------------------------------------

TEMPLATE_TEST_CASE("cancel dismisses a queued job at once and flags a running one",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job("00000000000000c1"), kNoLimits).job);
  REQUIRE(store->submit(make_job("00000000000000c2"), kNoLimits).job);
  auto running = store->claim(claim_as("w"));
  REQUIRE(running->id == "00000000000000c1");

  auto queued = store->request_cancel("00000000000000c2", kAll);
  CHECK(queued->status == JobStatus::Dismissed);
  CHECK(queued->finished);
  CHECK(store->request_cancel("00000000000000c2", kAll)->status == JobStatus::Dismissed);

  auto r = store->request_cancel("00000000000000c1", kAll);
  CHECK(r->status == JobStatus::Running);
  CHECK(r->cancel_requested);
  CHECK(r->message == "cancelling");
  CHECK(store->heartbeat(lease_of(*running), 60000, ProgressUpdate{}).cancel_requested);
  CHECK_FALSE(store->request_cancel("00000000000000ff", kAll));
  REQUIRE(store->finish(lease_of(*running), ending(JobStatus::Dismissed, "dismissed")));

  REQUIRE(store->submit(make_job("00000000000000c3"), kNoLimits).job);
  auto c3 = store->claim(claim_as("w"));
  REQUIRE(store->finish(lease_of(*c3), ending(JobStatus::Successful)));
  CHECK(store->request_cancel(c3->id, kAll)->status == JobStatus::Successful);  // final: unchanged
}

TEMPLATE_TEST_CASE("a principal sees and touches only its own jobs; an admin sees all",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit(make_job(hex_id(1), "alice"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(2), "bob"), kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(3), "alice"), kNoLimits).job);
  const Viewer alice = Viewer::of("alice"), bob = Viewer::of("bob"), admin = Viewer::of("root", true);

  CHECK(store->get(hex_id(1), alice));
  CHECK_FALSE(store->get(hex_id(1), bob));
  CHECK(store->get(hex_id(1), admin));
  CHECK_FALSE(store->get(hex_id(1), Viewer{}));  // nobody

  CHECK(ids_of(store->list(ListQuery{alice})) == std::vector<std::string>{hex_id(3), hex_id(1)});
  CHECK(ids_of(store->list(ListQuery{bob})) == std::vector<std::string>{hex_id(2)});
  CHECK(store->list(ListQuery{admin}).jobs.size() == 3);
  CHECK(store->list(ListQuery{Viewer::of("carol")}).jobs.empty());

  CHECK_FALSE(store->request_cancel(hex_id(1), bob));
  CHECK(store->get(hex_id(1), kAll)->status == JobStatus::Accepted);
  CHECK(store->request_cancel(hex_id(1), alice)->status == JobStatus::Dismissed);
  CHECK(store->remove(hex_id(1), bob).outcome == RemoveResult::Outcome::NotFound);
  CHECK(store->get(hex_id(1), kAll));
  CHECK(store->remove(hex_id(1), admin).outcome == RemoveResult::Outcome::Removed);
  CHECK_FALSE(store->tombstone(hex_id(1), bob));
  CHECK(store->tombstone(hex_id(1), alice));

  const auto by_owner = store->count(CountQuery{std::string("alice"), std::nullopt, false});
  CHECK(by_owner.accepted == 1);
  CHECK(by_owner.total() == 1);
}

TEMPLATE_TEST_CASE("remove takes a final job's record and leaves a tombstone; live jobs stay",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  auto keyed = make_job(hex_id(1), "alice");
  keyed.idempotency = NewJob::Key{"alice", "k", "h"};
  REQUIRE(store->submit(keyed, kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(2), "alice"), kNoLimits).job);
  const Viewer alice = Viewer::of("alice");

  CHECK(store->remove(hex_id(1), alice).outcome == RemoveResult::Outcome::NotFinal);  // accepted
  auto c = store->claim(claim_as("w"));
  REQUIRE(c->id == hex_id(1));
  CHECK(store->remove(hex_id(1), alice).outcome == RemoveResult::Outcome::NotFinal);  // running
  REQUIRE(store->finish(lease_of(*c), ending(JobStatus::Successful)));
  CHECK_FALSE(store->tombstone(hex_id(1), alice));

  const auto removed = store->remove(hex_id(1), alice);
  REQUIRE(removed.outcome == RemoveResult::Outcome::Removed);
  CHECK(removed.removed == std::vector<std::string>{hex_id(1)});
  CHECK_FALSE(store->get(hex_id(1), kAll));
  CHECK(store->claim_history(hex_id(1)).empty());
  const auto t = store->tombstone(hex_id(1), alice);
  REQUIRE(t);
  CHECK(t->owner == "alice");
  CHECK(t->reason == "removed");
  CHECK(t->removed > 0);
  CHECK(store->remove(hex_id(1), alice).outcome == RemoveResult::Outcome::NotFound);  // gone
  CHECK(ids_of(store->list(ListQuery{alice})) == std::vector<std::string>{hex_id(2)});

  // the key went with the job: the same key now makes a new one
  auto replay = make_job(hex_id(3), "alice");
  replay.idempotency = NewJob::Key{"alice", "k", "h"};
  CHECK(store->submit(replay, kNoLimits).outcome == SubmitResult::Outcome::Created);

  CHECK(store->forget_tombstones(now_ms() + 60'000) == 1);
  CHECK_FALSE(store->tombstone(hex_id(1), alice));
}

TEMPLATE_TEST_CASE("retention purges final jobs finished before a time, oldest first, in batches",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  for (int i = 1; i <= 5; ++i) REQUIRE(store->submit(make_job(hex_id(i), "alice"), kNoLimits).job);
  // 1, 2, 3 end in that order, far enough apart to put a cut between 2 and 3
  for (int i = 1; i <= 3; ++i) {
    auto c = store->claim(claim_as("w"));
    REQUIRE(c->id == hex_id(i));
    REQUIRE(store->finish(lease_of(*c), ending(i == 2 ? JobStatus::Failed : JobStatus::Successful)));
    pause_ms(50);
  }
  auto running = store->claim(claim_as("w"));  // 4 runs, 5 waits
  REQUIRE(running->id == hex_id(4));
  const Millis cut = *store->get(hex_id(2), kAll)->finished + 20;
  REQUIRE(*store->get(hex_id(3), kAll)->finished > cut);

  CHECK(store->purge_finished(cut, 1) == std::vector<std::string>{hex_id(1)});
  CHECK(store->purge_finished(cut, 100) == std::vector<std::string>{hex_id(2)});
  CHECK(store->purge_finished(cut, 100).empty());
  CHECK(store->get(hex_id(3), kAll));
  const auto t = store->tombstone(hex_id(2), kAll);
  REQUIRE(t);
  CHECK(t->reason == "retention");
  CHECK(t->owner == "alice");

  const auto everything = store->purge_finished(now_ms() + 3'600'000, 100);
  CHECK(everything == std::vector<std::string>{hex_id(3)});  // never running or accepted ones
  CHECK(store->get(hex_id(4), kAll)->status == JobStatus::Running);
  CHECK(store->get(hex_id(5), kAll)->status == JobStatus::Accepted);
}

// --- sweeps ----------------------------------------------------------------------------------

namespace {

std::vector<NewJob> points(int first, int n) {
  std::vector<NewJob> out;
  for (int i = 0; i < n; ++i) out.push_back(make_job(hex_id(first + i)));
  return out;
}

}  // namespace

TEMPLATE_TEST_CASE("a sweep is stored with all its children or not at all", "[store][contract]",
                   SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  const auto sweep = make_job(hex_id(0x50), "alice", "sph-drop-sweep");
  CHECK(store->submit_sweep(sweep, points(0x51, 3), SubmitLimits{3, 0, 0}).outcome ==
        SubmitResult::Outcome::QueueFull);  // 4 accepted jobs would exceed 3
  CHECK_FALSE(store->get(hex_id(0x50), kAll));
  CHECK_FALSE(store->get(hex_id(0x51), kAll));
  CHECK(store->count(CountQuery{}).total() == 0);
  CHECK(store->submit_sweep(sweep, points(0x51, 3), SubmitLimits{0, 3, 0}).outcome ==
        SubmitResult::Outcome::OwnerQueuedQuota);
  CHECK(store->count(CountQuery{}).total() == 0);

  auto keyed = sweep;
  keyed.idempotency = NewJob::Key{"alice", "sweep-key", "h"};
  const auto r = store->submit_sweep(keyed, points(0x51, 3), SubmitLimits{4, 0, 0});
  REQUIRE(r.outcome == SubmitResult::Outcome::Created);
  CHECK(r.job->id == hex_id(0x50));
  CHECK_FALSE(r.job->sweep_id);
  const auto child = store->get(hex_id(0x52), kAll);
  REQUIRE(child);
  CHECK(child->sweep_id == hex_id(0x50));
  CHECK(child->owner == "alice");  // the sweep's owner
  auto replay = store->submit_sweep(keyed, points(0x61, 3), kNoLimits);
  CHECK(replay.outcome == SubmitResult::Outcome::Replayed);
  CHECK(replay.job->id == hex_id(0x50));
  CHECK_FALSE(store->get(hex_id(0x61), kAll));
}

TEMPLATE_TEST_CASE("a sweep lists and counts its children and is claimed after they all end",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit_sweep(make_job(hex_id(0x50), "alice", "sph-drop-sweep"), points(0x51, 3),
                              kNoLimits).job);
  REQUIRE(store->submit(make_job(hex_id(0x70), "alice"), kNoLimits).job);  // not a point

  ListQuery children{Viewer::of("alice")};
  children.sweep_id = hex_id(0x50);
  CHECK(ids_of(store->list(children)) ==
        std::vector<std::string>{hex_id(0x53), hex_id(0x52), hex_id(0x51)});
  CHECK(store->count(CountQuery{std::nullopt, hex_id(0x50), false}).accepted == 3);
  CHECK_FALSE(store->queue_position(hex_id(0x50), kAll));  // waits for its children

  // the sweep is older than its points but is not claimed before they end
  for (int i = 0; i < 3; ++i) {
    CHECK_FALSE(store->claim(claim_as("sweeper", 60'000, {"sph-drop-sweep"})));
    auto c = store->claim(claim_as("w"));
    REQUIRE(c);
    CHECK(c->id == hex_id(0x51 + i));
    REQUIRE(store->finish(lease_of(*c), ending(i == 1 ? JobStatus::Failed : JobStatus::Successful)));
  }
  const auto counts = store->count(CountQuery{std::nullopt, hex_id(0x50), false});
  CHECK(counts.successful == 2);
  CHECK(counts.failed == 1);
  CHECK(counts.total() == 3);
  auto sweep = store->claim(claim_as("sweeper", 60'000, {"sph-drop-sweep"}));
  REQUIRE(sweep);
  CHECK(sweep->id == hex_id(0x50));
  REQUIRE(store->finish(lease_of(*sweep), ending(JobStatus::Successful)));

  const auto removed = store->remove(hex_id(0x50), Viewer::of("alice"));
  REQUIRE(removed.outcome == RemoveResult::Outcome::Removed);
  CHECK(removed.removed.size() == 4);  // the sweep and its points
  CHECK(store->tombstone(hex_id(0x52), Viewer::of("alice")));
  CHECK(store->get(hex_id(0x70), kAll));
}

TEMPLATE_TEST_CASE("cancelling a sweep cancels every child that has not ended",
                   "[store][contract]", SPHDROP_STORE_FACTORIES) {
  TestType factory;
  auto store = factory.open();
  REQUIRE(store->submit_sweep(make_job(hex_id(0x50), "alice", "sph-drop-sweep"), points(0x51, 3),
                              kNoLimits).job);
  auto done = store->claim(claim_as("w"));
  REQUIRE(store->finish(lease_of(*done), ending(JobStatus::Successful)));
  auto running = store->claim(claim_as("w"));
  REQUIRE(running->id == hex_id(0x52));
  CHECK(store->remove(hex_id(0x50), kAll).outcome == RemoveResult::Outcome::NotFinal);

  CHECK_FALSE(store->request_cancel(hex_id(0x50), Viewer::of("bob")));
  const auto sweep = store->request_cancel(hex_id(0x50), Viewer::of("alice"));
  REQUIRE(sweep);
  CHECK(sweep->status == JobStatus::Dismissed);
  CHECK(store->get(hex_id(0x51), kAll)->status == JobStatus::Successful);
  CHECK(store->get(hex_id(0x52), kAll)->cancel_requested);
  CHECK(store->get(hex_id(0x52), kAll)->status == JobStatus::Running);
  CHECK(store->get(hex_id(0x53), kAll)->status == JobStatus::Dismissed);
  CHECK(store->heartbeat(lease_of(*running), 60000, ProgressUpdate{}).cancel_requested);
  CHECK_FALSE(store->claim(claim_as("w")));
}
