// Who may see and do what with a job (issue 9, #4 and the DELETE semantics) over real HTTP:
// jobs belong to the principal that submitted them, others get 404 on everything under the job,
// in listings, as from_job and for cancel; an admin token sees all. DELETE answers at once:
// it cancels an accepted or running job (record kept) and removes a final one (then 410 on
// everything under it). The job's log, its queue position, quotas per principal (429) and
// retention. Every case ends by checking that /health answers within 1 s.
#include "jobs/job_log.h"
#include "jobs/retention.h"
#include "live_service.h"
#include "server/auth.h"
#include "server_process.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using namespace sphdrop::testing;
namespace fs = std::filesystem;

namespace {

json small_run(int steps = 40) {
  return {{"initial", {{"lattice", {8, 8}}}},
          {"time", {{"steps", steps}}},
          {"output", {{"energy_every", 10}, {"snapshot_every", 20}, {"frame_every", 0},
                      {"checkpoint_every", 20}}}};
}

json long_run() {
  return {{"initial", {{"lattice", {30, 30}}}},
          {"time", {{"steps", 1000000}}},
          {"output", {{"energy_every", 100}, {"snapshot_every", 0}, {"frame_every", 0},
                      {"checkpoint_every", 0}}}};
}

httplib::Client client_with(const LiveService& svc, const std::string& token) {
  httplib::Client c("127.0.0.1", svc.port());
  c.set_connection_timeout(5);
  c.set_read_timeout(10);
  c.set_bearer_token_auth(token.c_str());
  return c;
}

int status_of(httplib::Client& c, const std::string& path) {
  auto r = c.Get(path.c_str());
  return r ? r->status : -1;
}

bool lists(httplib::Client& c, const std::string& id) {
  const json page = parse_body(c.Get("/jobs?limit=1000"));
  for (const auto& j : page["jobs"])
    if (j["jobID"] == id) return true;
  return false;
}

}  // namespace

TEST_CASE("token lines: TOKEN [name=NAME] [admin]", "[auth]") {
  const auto t = server::TokenSet::from_tokens({"aaa name=alice", "bbb", "ccc name=root admin", "ddd name=alice"});
  CHECK(t.identify("Bearer aaa")->name == "alice");
  CHECK_FALSE(t.identify("Bearer aaa")->admin);
  CHECK(t.identify("Bearer bbb")->name == "token-2");
  CHECK(t.identify("Bearer ccc")->admin);
  CHECK(t.identify("Bearer ddd")->name == "alice");  // a second key of the same principal
  CHECK_FALSE(t.identify("Bearer name=alice"));
  CHECK_THROWS_WITH(server::TokenSet::from_tokens({"aaa root"}), Catch::Contains("unknown field 'root'"));
  CHECK_THROWS(server::TokenSet::from_tokens({"aaa name="}));
  CHECK_THROWS(server::TokenSet::from_tokens({"aaa name=a/b"}));
}

TEST_CASE("another principal's job is 404 everywhere and an admin sees all", "[http][auth][access]") {
  ServiceOptions o;
  o.tokens = {"alice-token-0123 name=alice", "bob-token-4567 name=bob", "root-token-89ab name=root admin"};
  LiveService svc(o);
  auto alice = client_with(svc, "alice-token-0123");
  auto bob = client_with(svc, "bob-token-4567");
  auto root = client_with(svc, "root-token-89ab");

  const std::string done = submit(alice, small_run());
  REQUIRE(wait_status(alice, done, {"successful", "failed"}, 60)["status"] == "successful");
  auto tagged = alice.Post("/processes/sph-drop/execution",
                           json{{"inputs", long_run()}, {"tags", {{"secret", "alice-study"}}}}.dump(),
                           "application/json");
  REQUIRE(tagged);
  REQUIRE(tagged->status == 201);
  const std::string running = json::parse(tagged->body)["jobID"];
  REQUIRE(wait_status(alice, running, {"running"}, 30)["status"] == "running");

  for (const std::string& id : {done, running}) {
    for (const char* under : {"", "/results", "/outputs", "/outputs/energy.csv", "/outputs/run.json", "/log"}) {
      CAPTURE(id, under);
      auto r = bob.Get(("/jobs/" + id + under).c_str());
      REQUIRE(r);
      CHECK(r->status == 404);
      CHECK(r->body.find("alice") == std::string::npos);
    }
    CHECK_FALSE(lists(bob, id));
    CHECK(lists(alice, id));
    CHECK(lists(root, id));
    CHECK(status_of(root, "/jobs/" + id) == 200);
  }
  CHECK(parse_body(bob.Get("/jobs"))["jobs"].dump().find("alice-study") == std::string::npos);
  // chaining from it: the same answer as for a job that does not exist
  auto chained = bob.Post("/processes/sph-drop/execution",
                          submit_body({{"initial", {{"from_job", done}}}, {"time", {{"steps", 10}}}}),
                          "application/json");
  REQUIRE(chained);
  CHECK(chained->status == 400);
  CHECK(chained->body.find("no such job") != std::string::npos);
  // cancelling it: 404, and it keeps running
  auto cancel = bob.Delete(("/jobs/" + running).c_str());
  REQUIRE(cancel);
  CHECK(cancel->status == 404);
  auto del_done = bob.Delete(("/jobs/" + done).c_str());
  REQUIRE(del_done);
  CHECK(del_done->status == 404);
  CHECK(fs::exists(svc.artifacts().job_dir(done)));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(parse_body(alice.Get(("/jobs/" + running).c_str()))["status"] == "running");
  // the owner chains from it, the admin cancels it
  const std::string child = submit(alice, {{"initial", {{"from_job", done}}}, {"time", {{"steps", 10}}}});
  CHECK(!child.empty());
  auto admin_cancel = root.Delete(("/jobs/" + running).c_str());
  REQUIRE(admin_cancel);
  CHECK(admin_cancel->status == 200);
  CHECK(wait_status(alice, running, {"dismissed"}, 10)["status"] == "dismissed");
  CHECK(healthy_within_1s(alice));
}

TEST_CASE("DELETE answers at once: cancelling until the worker stops", "[http][access]") {
  ServiceOptions o;
  o.start_workers = false;
  LiveService svc(o);
  auto c = svc.client();
  const std::string id = submit(c, long_run());
  // a worker elsewhere that is slow to notice (a long frame, say): it holds the job
  const auto claimed = svc.store().claim(jobs::ClaimRequest{"slow-worker", 60000, {}});
  REQUIRE(claimed);
  REQUIRE(claimed->id == id);
  const auto t0 = Clock::now();
  auto d = c.Delete(("/jobs/" + id).c_str());
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  REQUIRE(d);
  CHECK(d->status == 200);
  CHECK(took < 0.5);  // b6b9958 held the HTTP thread 2 s
  const json s = json::parse(d->body);
  CHECK(s["status"] == "running");
  CHECK(s["message"] == "cancelling");
  CHECK(parse_body(c.Get(("/jobs/" + id).c_str()))["message"] == "cancelling");
  jobs::Outcome stopped;
  stopped.status = jobs::JobStatus::Dismissed;
  stopped.message = "dismissed";
  REQUIRE(svc.store().finish(jobs::lease_of(*claimed), stopped));
  CHECK(parse_body(c.Get(("/jobs/" + id).c_str()))["status"] == "dismissed");
  CHECK(healthy_within_1s(c));
}

TEST_CASE("DELETE of a finished job removes it and its files: then 410 under it", "[http][access]") {
  LiveService svc;
  auto c = svc.client();
  const std::string id = submit(c, small_run());
  REQUIRE(wait_status(c, id, {"successful", "failed"}, 60)["status"] == "successful");
  REQUIRE(fs::exists(svc.artifacts().job_dir(id)));
  auto d = c.Delete(("/jobs/" + id).c_str());
  REQUIRE(d);
  CHECK(d->status == 200);
  CHECK(json::parse(d->body)["status"] == "dismissed");
  CHECK_FALSE(fs::exists(svc.artifacts().job_dir(id)));
  for (const char* under : {"", "/results", "/outputs", "/outputs/energy.csv", "/log"}) {
    CAPTURE(under);
    auto r = c.Get(("/jobs/" + id + under).c_str());
    REQUIRE(r);
    CHECK(r->status == 410);
    CHECK(json::parse(r->body)["type"] == "/problems/job-gone");
  }
  CHECK(c.Delete(("/jobs/" + id).c_str())->status == 410);
  CHECK_FALSE(lists(c, id));
  CHECK(status_of(c, "/jobs/0123456789abcdef0123456789abcdef") == 404);  // never existed
  CHECK(healthy_within_1s(c));
}

TEST_CASE("the job's log: its attempts and failure, as text, linked from the status", "[http][access]") {
  LiveService svc;
  auto c = svc.client();
  json blow_up = small_run(200);
  blow_up["time"]["dt"] = 2.0;
  const std::string id = submit(c, blow_up);
  const json end = wait_status(c, id, {"failed", "successful"}, 60);
  REQUIRE(end["status"] == "failed");
  bool linked = false;
  for (const auto& l : end["links"])
    if (l["rel"] == "log" && l["type"] == "text/plain" && l["href"] == svc.base() + "/jobs/" + id + "/log")
      linked = true;
  CHECK(linked);
  auto log = c.Get(("/jobs/" + id + "/log").c_str());
  REQUIRE(log);
  CHECK(log->status == 200);
  CHECK(log->get_header_value("Content-Type").rfind("text/plain", 0) == 0);
  CAPTURE(log->body);
  CHECK(log->body.find("attempt 1 on ") != std::string::npos);
  CHECK(log->body.find("failed: ") != std::string::npos);
  CHECK(log->body.find(end["failure"]["reason"].get<std::string>()) != std::string::npos);
  CHECK(log->body.find(svc.dir().string()) == std::string::npos);
  auto last = c.Get(("/jobs/" + id + "/log?tail=1").c_str());
  REQUIRE(last);
  CHECK(std::count(last->body.begin(), last->body.end(), '\n') == 1);
  CHECK(last->body.find("failed: ") != std::string::npos);
  for (const char* bad : {"0", "-1", "x", "100001"}) CHECK(status_of(c, "/jobs/" + id + "/log?tail=" + bad) == 400);
  CHECK(healthy_within_1s(c));
}

TEST_CASE("accepted jobs show their queue position", "[http][access]") {
  ServiceOptions o;
  o.start_workers = false;
  LiveService svc(o);
  auto c = svc.client();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(submit(c, small_run()));
  for (int i = 0; i < 3; ++i) CHECK(parse_body(c.Get(("/jobs/" + ids[i]).c_str()))["queue_position"] == i + 1);
  REQUIRE(c.Delete(("/jobs/" + ids[0]).c_str())->status == 200);  // dismissed before it started
  CHECK_FALSE(parse_body(c.Get(("/jobs/" + ids[0]).c_str())).contains("queue_position"));
  CHECK(parse_body(c.Get(("/jobs/" + ids[1]).c_str()))["queue_position"] == 1);
  CHECK(parse_body(c.Get(("/jobs/" + ids[2]).c_str()))["queue_position"] == 2);
  CHECK(healthy_within_1s(c));
}

TEST_CASE("quotas per principal: 429 with Retry-After, other principals unaffected", "[http][access]") {
  ServiceOptions o;
  o.start_workers = false;
  o.tokens = {"alice-token-0123 name=alice", "bob-token-4567 name=bob"};
  o.limits.owner_max_queued = 2;
  o.limits.owner_max_bytes = 4 << 20;
  LiveService svc(o);
  auto alice = client_with(svc, "alice-token-0123");
  auto bob = client_with(svc, "bob-token-4567");
  submit(alice, small_run());
  submit(alice, small_run());
  auto third = alice.Post("/processes/sph-drop/execution", submit_body(small_run()), "application/json");
  REQUIRE(third);
  CHECK(third->status == 429);
  CHECK(third->has_header("Retry-After"));
  CHECK(json::parse(third->body)["detail"].get<std::string>().find("owner_max_queued") != std::string::npos);
  submit(bob, small_run());
  // disk: the new job's estimate counts (a snapshot every step of 900 particles is ~30 MB)
  json big = {{"time", {{"steps", 100}}}, {"output", {{"snapshot_every", 1}}}};
  auto heavy = bob.Post("/processes/sph-drop/execution", submit_body(big), "application/json");
  REQUIRE(heavy);
  CHECK(heavy->status == 429);
  CHECK(json::parse(heavy->body)["detail"].get<std::string>().find("owner_max_bytes") != std::string::npos);
  CHECK(healthy_within_1s(alice));
}

TEST_CASE("retention removes finished jobs with their files and they answer 410", "[restart][access]") {
  TempDir dir("retention");
  const fs::path data = dir.path() / "data", log = dir.path() / "serve.log";
  std::string done, waiting;
  {
    ServerProcess server(data, log);
    auto c = server.client();
    done = submit(c, small_run());
    REQUIRE(wait_status(c, done, {"successful", "failed"}, 60)["status"] == "successful");
    CHECK(server.terminate(10) == 0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // keep jobs 1 s (1.2e-5 days): the pass at start-up removes the finished one
  ServerProcess again(data, log, {"--retention-days", "0.000012"});
  auto c = again.client();
  waiting = submit(c, long_run());
  CHECK(eventually([&] { return status_of(c, "/jobs/" + done) == 410; }, 10));
  CHECK(eventually([&] { return !fs::exists(data / "jobs" / done); }, 5));  // deleted after the record
  CHECK(status_of(c, "/jobs/" + waiting) == 200);  // not finished: kept
  REQUIRE(c.Delete(("/jobs/" + waiting).c_str()));
  CHECK(again.terminate(10) == 0);
}
