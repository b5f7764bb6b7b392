// The HTTP API end to end over 127.0.0.1 with the real simulation: submit, poll, download,
// cancel, chaining, documents, paging, idempotency and the queue limit.
#include "core/config/schema.h"
#include "server/input_schema.h"
#include "live_service.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <set>
#include <sstream>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

json small_run(int steps = 300) {
  return {{"initial", {{"lattice", {8, 8}}}},
          {"time", {{"steps", steps}}},
          {"output",
           {{"energy_every", 20}, {"snapshot_every", 100}, {"frame_every", 100},
            {"checkpoint_every", 100}}}};
}

/// Long enough to still be running seconds later; cancelled by the tests.
json long_run() {
  return {{"initial", {{"lattice", {30, 30}}}},
          {"time", {{"steps", 1000000}}},
          {"output", {{"energy_every", 20}, {"snapshot_every", 0}, {"frame_every", 0},
                      {"checkpoint_every", 0}}}};
}

std::vector<std::string> csv_lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

/// Column `name` of the first and last data rows of an energy.csv.
std::pair<double, double> first_last(const std::string& csv, const std::string& name) {
  auto lines = csv_lines(csv);
  std::stringstream hs(lines.at(0));
  int col = -1, i = 0;
  for (std::string h; std::getline(hs, h, ','); ++i)
    if (h == name) col = i;
  if (col < 0) throw std::runtime_error("no column " + name);
  auto value = [&](const std::string& row) {
    std::stringstream rs(row);
    std::string v;
    for (int k = 0; k <= col; ++k) std::getline(rs, v, ',');
    return std::stod(v);
  };
  return {value(lines.at(1)), value(lines.back())};
}

std::string path_of(const std::string& href, const LiveService& s) {
  REQUIRE(href.rfind(s.base(), 0) == 0);
  return href.substr(s.base().size());
}

}  // namespace

TEST_CASE("submit, poll until successful, download energy.csv, a .vtp and a frame", "[http]") {
  LiveService svc;
  auto c = svc.client();
  c.set_default_headers({{"Prefer", "respond-async"}});
  auto r = c.Post("/processes/sph-drop/execution", submit_body(small_run()), "application/json");
  REQUIRE(r);
  REQUIRE(r->status == 201);
  CHECK(r->get_header_value("Content-Type") == "application/json");
  CHECK(r->get_header_value("Preference-Applied") == "respond-async");
  const json created = json::parse(r->body);
  const std::string id = created["jobID"];
  CHECK(created["type"] == "process");
  CHECK(created["processID"] == "sph-drop");
  CHECK((created["status"] == "accepted" || created["status"] == "running"));
  const std::string location = r->get_header_value("Location");
  CHECK(location == svc.base() + "/jobs/" + id);

  // visible at once: the row was committed before the 201
  auto first = c.Get(path_of(location, svc).c_str());
  REQUIRE(first);
  CHECK(first->status == 200);

  const json done = wait_status(c, id, {"successful", "failed"}, 60);
  REQUIRE(done["status"] == "successful");
  CHECK(done["progress"] == 100);
  CHECK(done["sim"]["step"] == 300);
  CHECK(done["sim"]["particles"] == 64);
  CHECK(done["sim"]["t_end"].get<double>() == Approx(1.5));
  CHECK(done["sim"].contains("e_total"));
  CHECK(done.contains("started"));
  CHECK(done.contains("finished"));
  CHECK_FALSE(done.contains("failure"));

  auto res = c.Get(("/jobs/" + id + "/results").c_str());
  REQUIRE(res);
  REQUIRE(res->status == 200);
  const json results = json::parse(res->body);
  CHECK(results["energy_log"]["type"] == "text/csv");
  CHECK(results["snapshots"]["count"].get<int>() >= 4);  // steps 0, 100, 200, 300

  auto csv = c.Get(path_of(results["energy_log"]["href"], svc).c_str());
  REQUIRE(csv);
  REQUIRE(csv->status == 200);
  CHECK(csv->get_header_value("Content-Type") == "text/csv");
  const auto lines = csv_lines(csv->body);
  REQUIRE(lines.size() == 1 + 300 / 20 + 1);
  CHECK(lines[0].rfind("step,time,", 0) == 0);
  CHECK(lines.back().rfind("300,", 0) == 0);

  auto vtp = c.Get(path_of(results["final_snapshot"]["href"], svc).c_str());
  REQUIRE(vtp);
  REQUIRE(vtp->status == 200);
  CHECK(vtp->get_header_value("Content-Type") == "application/xml");
  CHECK(vtp->body.find("<VTKFile") != std::string::npos);
  CHECK(vtp->body.find("PolyData") != std::string::npos);
  CHECK(vtp->get_header_value("Content-Length") == std::to_string(vtp->body.size()));

  // ranges and validators on a streamed file
  auto part = c.Get(path_of(results["energy_log"]["href"], svc).c_str(), {{"Range", "bytes=5-14"}});
  REQUIRE(part);
  CHECK(part->status == 206);
  CHECK(part->body == csv->body.substr(5, 10));
  CHECK(part->get_header_value("Content-Range") ==
        "bytes 5-14/" + std::to_string(csv->body.size()));
  auto tail = c.Get(path_of(results["energy_log"]["href"], svc).c_str(), {{"Range", "bytes=-7"}});
  REQUIRE(tail);
  CHECK(tail->status == 206);
  CHECK(tail->body == csv->body.substr(csv->body.size() - 7));
  auto beyond = c.Get(path_of(results["energy_log"]["href"], svc).c_str(),
                      {{"Range", "bytes=99999999-"}});
  REQUIRE(beyond);
  CHECK(beyond->status == 416);
  CHECK(beyond->get_header_value("Content-Type") == "application/problem+json");
  const std::string etag = csv->get_header_value("ETag");
  REQUIRE_FALSE(etag.empty());
  auto cached = c.Get(path_of(results["energy_log"]["href"], svc).c_str(), {{"If-None-Match", etag}});
  REQUIRE(cached);
  CHECK(cached->status == 304);

  auto listing = c.Get(("/jobs/" + id + "/outputs").c_str());
  REQUIRE(listing);
  REQUIRE(listing->status == 200);
  INFO("listing: " << listing->body.substr(0, 600));
  std::map<std::string, json> by_name;
  const json listed = json::parse(listing->body);
  for (const auto& o : listed["outputs"]) by_name[o["name"].get<std::string>()] = o;
  for (const char* name : {"energy.csv", "particles.pvd", "run.json", "checkpoint.bin"})
    CHECK(by_name.count(name) == 1);
  CHECK(by_name["run.json"]["media_type"] == "application/json");
  CHECK(by_name["checkpoint.bin"]["media_type"] == "application/octet-stream");
  CHECK(by_name["energy.csv"]["bytes"] == csv->body.size());
  int snapshots = 0;
  for (const auto& [name, o] : by_name)
    if (o["kind"] == "snapshot") {
      ++snapshots;
      CHECK(o["media_type"] == "application/xml");
    }
  CHECK(snapshots >= 4);

  // frames come from the render module's sink, which every build has
  REQUIRE(render::make_frame_sink(RunConfig::from_json(small_run())) != nullptr);
  auto frames = c.Get(("/jobs/" + id + "/outputs?kind=frame").c_str());
  REQUIRE(frames);
  const json frame_list = json::parse(frames->body)["outputs"];
  REQUIRE(frame_list.size() >= 1);
  auto png = c.Get(path_of(frame_list[0]["href"], svc).c_str());
  REQUIRE(png);
  CHECK(png->status == 200);
  CHECK(png->get_header_value("Content-Type") == "image/png");
  CHECK(png->body.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_CASE("a running job serves its energy log and outputs, then a cancel stops it", "[http]") {
  LiveService svc;
  auto c = svc.client();
  const std::string id = submit(c, long_run());
  json running;
  REQUIRE(eventually([&] {
    running = parse_body(c.Get(("/jobs/" + id).c_str()));
    return running["status"] == "running" && running["sim"].value("step", 0) > 0;
  }, 30));
  CHECK(running["progress"].get<int>() >= 0);
  CHECK(running["progress"].get<int>() < 100);
  CHECK(running["message"].get<std::string>().rfind("step ", 0) == 0);
  CHECK(running["sim"]["total_steps"] == 1000000);
  auto status = c.Get(("/jobs/" + id).c_str());
  CHECK(status->get_header_value("Retry-After") == "2");
  REQUIRE(eventually([&] {
    return parse_body(c.Get(("/jobs/" + id).c_str())).contains("eta_seconds");
  }, 10));

  auto not_ready = c.Get(("/jobs/" + id + "/results").c_str());
  REQUIRE(not_ready);
  CHECK(not_ready->status == 404);
  CHECK(json::parse(not_ready->body)["type"] ==
        "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/result-not-ready");

  auto listing = parse_body(c.Get(("/jobs/" + id + "/outputs").c_str()));
  bool has_energy = false;
  for (const auto& o : listing["outputs"]) has_energy |= o["name"] == "energy.csv";
  CHECK(has_energy);
  CHECK(listing["status"] == "running");
  auto csv = c.Get(("/jobs/" + id + "/outputs/energy.csv").c_str());
  REQUIRE(csv);
  REQUIRE(csv->status == 200);
  CHECK(csv_lines(csv->body).size() >= 2);  // header and flushed rows, mid-run

  const auto t0 = Clock::now();
  auto del = c.Delete(("/jobs/" + id).c_str());
  REQUIRE(del);
  REQUIRE(del->status == 200);
  json after = json::parse(del->body);
  if (after["status"] == "running") CHECK(after["message"] == "cancelling");  // answered at once
  if (after["status"] != "dismissed") after = wait_status(c, id, {"dismissed"}, 1.0);
  const double stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
  CHECK(after["status"] == "dismissed");
  CHECK(stop_s < 1.0);
  INFO("cancel to dismissed: " << stop_s << " s");

  // the worker really stopped: the log no longer grows, and the worker takes new jobs
  const auto size_then = std::filesystem::file_size(svc.artifacts().job_dir(id) / "energy.csv");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  CHECK(std::filesystem::file_size(svc.artifacts().job_dir(id) / "energy.csv") == size_then);
  CHECK(svc.pool().busy() == 0);

  CHECK(parse_body(c.Get(("/jobs/" + id).c_str()))["status"] == "dismissed");  // record kept
  CHECK(c.Get(("/jobs/" + id + "/results").c_str())->status == 410);
  // DELETE on a dismissed (final) job removes it with its files; then everything is 410 Gone
  auto again = c.Delete(("/jobs/" + id).c_str());
  REQUIRE(again);
  CHECK(again->status == 200);
  CHECK(json::parse(again->body)["status"] == "dismissed");
  CHECK_FALSE(std::filesystem::exists(svc.artifacts().job_dir(id)));
  for (const char* path : {"", "/results", "/outputs", "/outputs/energy.csv", "/log"})
    CHECK(c.Get(("/jobs/" + id + std::string(path)).c_str())->status == 410);
  CHECK(c.Delete(("/jobs/" + id).c_str())->status == 410);
}

TEST_CASE("a job chained with from_job starts from the other job's final state", "[http]") {
  LiveService svc;
  auto c = svc.client();
  const std::string a = submit(c, small_run(200));
  REQUIRE(wait_status(c, a, {"successful", "failed"}, 60)["status"] == "successful");

  json cont = {{"initial", {{"from_job", a}}},
               {"time", {{"steps", 100}}},
               {"output", {{"energy_every", 20}, {"snapshot_every", 50}, {"checkpoint_every", 50}}}};
  const std::string b = submit(c, cont);
  const json done = wait_status(c, b, {"successful", "failed"}, 60);
  REQUIRE(done["status"] == "successful");
  CHECK(done["from_job"] == a);
  CHECK(done["sim"]["particles"] == 64);
  bool derived = false;
  for (const auto& l : done["links"]) derived |= l["rel"] == "derived-from";
  CHECK(derived);

  // B's first energy row is A's last state
  const auto csv_a = c.Get(("/jobs/" + a + "/outputs/energy.csv").c_str())->body;
  const auto csv_b = c.Get(("/jobs/" + b + "/outputs/energy.csv").c_str())->body;
  const double e_a_end = first_last(csv_a, "e_total").second;
  const double e_b_start = first_last(csv_b, "e_total").first;
  CHECK(e_b_start == Approx(e_a_end).epsilon(1e-9));
  const double t_a_end = first_last(csv_a, "t_mean").second;
  CHECK(first_last(csv_b, "t_mean").first == Approx(t_a_end).epsilon(1e-9));

  // only successful jobs can be continued
  const std::string running = submit(c, long_run());
  wait_status(c, running, {"running"}, 30);
  auto refused = c.Post("/processes/sph-drop/execution",
                        submit_body({{"initial", {{"from_job", running}}}}), "application/json");
  REQUIRE(refused);
  CHECK(refused->status == 400);
  const json p = json::parse(refused->body);
  REQUIRE(p["errors"].size() == 1);
  CHECK(p["errors"][0]["pointer"] == "/inputs/initial/from_job");
  c.Delete(("/jobs/" + running).c_str());
}

TEST_CASE("the landing page, conformance, process description, OpenAPI and service info",
          "[http]") {
  jobs::Limits limits;
  limits.max_particles = 12345;
  LiveService svc({1, false, limits, {}});
  auto c = svc.client();
  const json landing = parse_body(c.Get("/"));
  std::set<std::string> rels;
  for (const auto& l : landing["links"]) rels.insert(l["rel"]);
  for (const char* rel : {"service-desc", "http://www.opengis.net/def/rel/ogc/1.0/conformance",
                          "http://www.opengis.net/def/rel/ogc/1.0/processes",
                          "http://www.opengis.net/def/rel/ogc/1.0/job-list"})
    CHECK(rels.count(rel) == 1);
  const json conf = parse_body(c.Get("/conformance"));
  std::set<std::string> classes(conf["conformsTo"].begin(), conf["conformsTo"].end());
  CHECK(classes.count("http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/core") == 1);
  CHECK(classes.count("http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/dismiss") == 1);

  const json procs = parse_body(c.Get("/processes"));
  REQUIRE(procs["processes"].size() == 2);
  CHECK(procs["processes"][0]["id"] == "sph-drop");
  CHECK(procs["processes"][1]["id"] == "sph-drop-sweep");
  const json sweep = parse_body(c.Get("/processes/sph-drop-sweep"));
  CHECK(sweep["inputs"]["base"]["schema"] == server::service_input_schema_oas30());
  CHECK(sweep["inputs"].contains("points"));
  CHECK(sweep["inputs"].contains("vary"));
  CHECK(sweep["outputs"].contains("summary"));
  const json desc = parse_body(c.Get("/processes/sph-drop"));
  CHECK(desc["jobControlOptions"] == json({"async-execute", "dismiss"}));
  // the inputs are the run-configuration schema itself, generated from one table (as OpenAPI
  // 3.0 Schema Objects, without the server-side from_checkpoint)
  const json schema = server::service_input_schema_oas30();
  for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it)
    CHECK(desc["inputs"][it.key()]["schema"] == *it);
  CHECK(desc["inputs"]["initial"]["schema"]["properties"].contains("lattice"));
  CHECK_FALSE(desc["inputs"]["initial"]["schema"]["properties"].contains("from_checkpoint"));

  auto oa = c.Get("/openapi.json");
  REQUIRE(oa);
  CHECK(oa->status == 200);
  const json api = json::parse(oa->body);
  CHECK(api["openapi"] == "3.0.3");
  for (const char* p : {"/processes/{processID}/execution", "/jobs", "/jobs/{jobID}",
                        "/jobs/{jobID}/results", "/jobs/{jobID}/outputs/{name}", "/health"})
    CHECK(api["paths"].contains(p));
  CHECK(api["components"]["schemas"]["runConfiguration"]["properties"] == schema["properties"]);

  const json info = parse_body(c.Get("/service-info"));
  CHECK(info["limits"]["max_particles_per_job"] == 12345);
  CHECK(info["limits"]["max_body_bytes"] == 256 * 1024);
  CHECK(info["limits"].contains("max_wall_seconds_per_job"));
  CHECK(info["limits"].contains("max_queued_jobs"));
  CHECK(info["limits"].contains("max_particle_steps_per_job"));
  CHECK(info["status_mapping"].size() == 5);
  CHECK(info["auth"]["required"] == false);

  CHECK(c.Get("/health")->status == 200);  // an API-only node (no workers) is healthy
}

TEST_CASE("/health reports 503 when the worker pool is gone", "[http]") {
  LiveService svc({1, true, {}, {}});
  auto c = svc.client();
  auto ok = c.Get("/health");
  REQUIRE(ok);
  CHECK(ok->status == 200);
  CHECK(json::parse(ok->body)["workers"]["alive"] == 1);
  svc.pool().shutdown();
  auto h = c.Get("/health");
  REQUIRE(h);
  CHECK(h->status == 503);
  CHECK(json::parse(h->body)["status"] == "unavailable");
  CHECK(h->get_header_value("Retry-After") == "5");  // load balancers and clients back off
}

TEST_CASE("the job list is newest first with cursor paging and filters", "[http]") {
  LiveService svc({1, false, {}, {}});  // workers idle: jobs stay accepted
  auto c = svc.client();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(submit(c, small_run()));
  std::vector<std::string> seen;
  std::string next = "/jobs?limit=2";
  int pages = 0;
  while (!next.empty()) {
    const json page = parse_body(c.Get(next.c_str()));
    ++pages;
    for (const auto& j : page["jobs"]) seen.push_back(j["jobID"]);
    next.clear();
    for (const auto& l : page["links"])
      if (l["rel"] == "next") next = path_of(l["href"], svc);
  }
  CHECK(pages == 3);
  REQUIRE(seen == std::vector<std::string>(ids.rbegin(), ids.rend()));
  CHECK(parse_body(c.Get("/jobs?status=accepted"))["jobs"].size() == 5);
  CHECK(parse_body(c.Get("/jobs?status=running,successful"))["jobs"].empty());
  CHECK(parse_body(c.Get("/jobs?processID=other"))["jobs"].empty());
  CHECK(parse_body(c.Get("/jobs?processID=sph-drop"))["jobs"].size() == 5);
}

TEST_CASE("Idempotency-Key replays the job, a changed body is refused, the queue limit holds",
          "[http]") {
  jobs::Limits limits;
  limits.max_queued = 2;
  LiveService svc({1, false, limits, {}});
  auto c = svc.client();
  httplib::Headers key = {{"Idempotency-Key", "run-42"}};
  auto a = c.Post("/processes/sph-drop/execution", key, submit_body(small_run()), "application/json");
  REQUIRE(a);
  REQUIRE(a->status == 201);
  auto b = c.Post("/processes/sph-drop/execution", key, submit_body(small_run()), "application/json");
  REQUIRE(b);
  CHECK(b->status == 201);
  CHECK(b->get_header_value("Idempotency-Replayed") == "true");
  CHECK(json::parse(b->body)["jobID"] == json::parse(a->body)["jobID"]);
  CHECK(b->get_header_value("Location") == a->get_header_value("Location"));
  auto changed = c.Post("/processes/sph-drop/execution", key, submit_body(small_run(100)),
                        "application/json");
  REQUIRE(changed);
  CHECK(changed->status == 422);
  CHECK(json::parse(changed->body)["type"] == "/problems/idempotency-key-reuse");

  submit(c, small_run());  // second accepted job: the queue is full now
  auto full = c.Post("/processes/sph-drop/execution", submit_body(small_run()), "application/json");
  REQUIRE(full);
  CHECK(full->status == 503);
  CHECK(full->get_header_value("Retry-After") == "30");
  CHECK(json::parse(full->body)["type"] == "/problems/queue-full");
  CHECK(parse_body(c.Get("/jobs"))["jobs"].size() == 2);
  // the replay of a stored job still works while the queue is full
  auto replay = c.Post("/processes/sph-drop/execution", key, submit_body(small_run()), "application/json");
  CHECK(replay->status == 201);
}
