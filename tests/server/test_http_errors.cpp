// Bad requests: each gets the right status and an application/problem+json body (with JSON
// pointers for invalid inputs), and the server stays healthy. Plus bearer-token auth.
#include "jobs/log.h"
#include "live_service.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <mutex>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

struct BadRequest {
  std::string label;
  std::string request;  // raw HTTP/1.1, sent verbatim
  int status;
  std::string type;                   // expected problem type (suffix match)
  std::vector<std::string> pointers;  // each must be among errors[].pointer
};

std::string post(const std::string& path, const std::string& body,
                 const std::string& content_type = "application/json",
                 const std::string& extra_headers = "") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: " +
         content_type + "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n" +
         extra_headers + "\r\n" + body;
}

std::string get(const std::string& path, const std::string& extra_headers = "") {
  return "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra_headers +
         "\r\n";
}

const std::string kExec = "/processes/sph-drop/execution";
const std::string kOgc = "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void check_healthy(int port) {
  const auto r = raw_request(port, get("/health"));
  REQUIRE(raw_status(r) == 200);
}

}  // namespace

TEST_CASE("a table of bad requests: right status, problem body, server still healthy", "[http][errors]") {
  LiveService svc({1, false, {}, {}});  // nothing runs: refused requests must not create jobs
  auto c = svc.client();
  const std::string job = submit(c, {{"time", {{"steps", 10}}}, {"initial", {{"lattice", {6, 6}}}}});
  const std::string jobs_before = std::to_string(parse_body(c.Get("/jobs"))["jobs"].size());

  const std::string big(300 * 1024, ' ');
  const std::vector<BadRequest> table = {
      {"not JSON", post(kExec, "{\"inputs\": "), 400, "/problems/invalid-json", {""}},
      {"NaN literal", post(kExec, "{\"inputs\": {\"fluid\": {\"a\": NaN}}}"), 400,
       "/problems/invalid-json", {""}},
      {"number overflow", post(kExec, "{\"inputs\": {\"fluid\": {\"a\": 1e999}}}"), 400,
       "/problems/invalid-json", {""}},
      {"not an object", post(kExec, "[1, 2]"), 400, "/problems/invalid-input", {""}},
      {"no inputs", post(kExec, "{}"), 400, "/problems/invalid-input", {"/inputs"}},
      {"wrong types",
       post(kExec, R"({"inputs": {"initial": {"lattice": [8, "x"]}, "time": {"dt": "fast"},
                      "output": {"frames": 3}}})"),
       400, "/problems/invalid-input",
       {"/inputs/initial/lattice/1", "/inputs/time/dt", "/inputs/output/frames"}},
      {"unknown keys",
       post(kExec, R"({"inputs": {"initial": {"colour": "red"}, "bogus": 1}, "extra": true})"), 400,
       "/problems/invalid-input", {"/inputs/initial/colour", "/inputs/bogus", "/extra"}},
      {"negative values",
       post(kExec, R"({"inputs": {"fluid": {"shear_viscosity": -1}, "kernel": {"adke": {"k": -0.5}},
                      "time": {"steps": -10}}})"),
       400, "/problems/invalid-input",
       {"/inputs/fluid/shear_viscosity", "/inputs/kernel/adke/k", "/inputs/time/steps"}},
      {"huge lattice", post(kExec, R"({"inputs": {"initial": {"lattice": [2000, 2000]}}})"), 400,
       "/problems/invalid-input", {"/inputs/initial/lattice"}},
      {"lattice beyond the schema", post(kExec, R"({"inputs": {"initial": {"lattice": [9000, 9000]}}})"),
       400, "/problems/invalid-input", {"/inputs/initial/lattice/0", "/inputs/initial/lattice/1"}},
      {"too costly",
       post(kExec, R"({"inputs": {"initial": {"lattice": [100, 100]}, "time": {"steps": 90000000}}})"),
       400, "/problems/invalid-input", {"/inputs/time/steps"}},
      {"server-side path", post(kExec, R"({"inputs": {"initial": {"from_checkpoint": "/etc/passwd"}}})"),
       400, "/problems/invalid-input", {"/inputs/initial/from_checkpoint"}},
      {"unknown from_job", post(kExec, R"({"inputs": {"initial": {"from_job": "0123456789abcdef"}}})"),
       400, "/problems/invalid-input", {"/inputs/initial/from_job"}},
      {"bad tags", post(kExec, R"({"inputs": {}, "tags": {"n": 5}})"), 400, "/problems/invalid-input",
       {"/tags/n"}},
      // callbacks only to loopback unless the operator allows other hosts (--callback-allow)
      {"subscriber", post(kExec, R"({"inputs": {}, "subscriber": {"successUri": "http://x"}})"), 400,
       "/problems/invalid-input", {"/subscriber/successUri"}},
      {"form body", post(kExec, "inputs=1", "application/x-www-form-urlencoded"), 415,
       "/problems/unsupported-media-type", {}},
      {"bad Idempotency-Key", post(kExec, "{\"inputs\": {}}", "application/json",
                                   "Idempotency-Key: has space\r\n"),
       400, "/problems/invalid-idempotency-key", {}},
      {"unknown process (POST)", post("/processes/nope/execution", "{\"inputs\": {}}"), 404,
       kOgc + "no-such-process", {}},
      {"unknown process (GET)", get("/processes/nope"), 404, kOgc + "no-such-process", {}},
      {"unknown job", get("/jobs/0123456789abcdef"), 404, kOgc + "no-such-job", {}},
      {"malformed job id", get("/jobs/not-a-job-id"), 404, kOgc + "no-such-job", {}},
      {"encoded slashes in a job id", get("/jobs/..%2f..%2fetc"), 404, "/problems/not-found", {}},
      {"unknown job results", get("/jobs/0123456789abcdef/results"), 404, kOgc + "no-such-job", {}},
      {"unknown job outputs", get("/jobs/0123456789abcdef/outputs"), 404, kOgc + "no-such-job", {}},
      {"unknown job (DELETE)",
       "DELETE /jobs/0123456789abcdef HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 404,
       kOgc + "no-such-job", {}},
      {"queued job results", get("/jobs/" + job + "/results"), 404, kOgc + "result-not-ready", {}},
      {"path traversal", get("/jobs/" + job + "/outputs/../../jobs.db"), 400,
       "/problems/invalid-output-name", {}},
      {"encoded traversal", get("/jobs/" + job + "/outputs/%2e%2e/%2e%2e/jobs.db"), 400,
       "/problems/invalid-output-name", {}},
      {"absolute output name", get("/jobs/" + job + "/outputs//etc/passwd"), 400,
       "/problems/invalid-output-name", {}},
      {"missing output", get("/jobs/" + job + "/outputs/nothing.csv"), 404, "/problems/no-such-output", {}},
      {"bad limit", get("/jobs?limit=0"), 400, "/problems/invalid-parameter", {}},
      {"bad status filter", get("/jobs?status=finished"), 400, "/problems/invalid-parameter", {}},
      {"bad cursor", get("/jobs?cursor=zzz"), 400, "/problems/invalid-parameter", {}},
      {"unknown route", get("/nope"), 404, "/problems/not-found", {}},
      {"bad Range header", get("/jobs/" + job + "/outputs/energy.csv", "Range: bytes=x\r\n"), 416,
       "/problems/range-not-satisfiable", {}},
      // the body limits, checked before the body is read
      {"oversized body", post(kExec, big), 413, "/problems/payload-too-large", {}},
      {"oversized Content-Length, no body sent",
       "POST " + kExec + " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
       "Content-Length: 100000000\r\n\r\n",
       413, "/problems/payload-too-large", {}},
      {"chunked body",
       "POST " + kExec + " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
       "Transfer-Encoding: chunked\r\n\r\nd\r\n{\"inputs\":{}}\r\n0\r\n\r\n",
       411, "/problems/length-required", {}},
      {"gzip body",
       post(kExec, std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00", 8), "application/json",
            "Content-Encoding: gzip\r\n"),
       415, "/problems/unsupported-content-encoding", {}},
  };

  for (const auto& row : table) {
    INFO("case: " << row.label);
    const std::string resp = raw_request(svc.port(), row.request);
    CHECK(raw_status(resp) == row.status);
    CHECK(raw_header(resp, "Content-Type") == "application/problem+json");
    CHECK(raw_header(resp, "EXCEPTION_WHAT").empty());
    const json body = raw_body_json(resp);
    REQUIRE(body.is_object());
    CHECK(body["status"] == row.status);
    CHECK(ends_with(body.value("type", ""), row.type));
    CHECK(body.contains("title"));
    std::vector<std::string> pointers;
    for (const auto& e : body.value("errors", json::array())) pointers.push_back(e.value("pointer", "?"));
    for (const auto& p : row.pointers) {
      INFO("pointer " << p << " in " << body.dump());
      CHECK(std::find(pointers.begin(), pointers.end(), p) != pointers.end());
    }
    check_healthy(svc.port());
  }
  // none of them created a job
  CHECK(std::to_string(parse_body(c.Get("/jobs"))["jobs"].size()) == jobs_before);
  // "all invalid inputs at once": the negative-values row lists three problems in one answer
}

TEST_CASE("with --token-file every endpoint but /health needs the bearer token", "[http][auth]") {
  const std::string token = "s3cret-token-value-7f1d";
  std::mutex m;
  std::vector<std::string> log;
  jobs::set_log_sink([&](const std::string& line) {
    std::lock_guard<std::mutex> lock(m);
    log.push_back(line);
  });
  {
    LiveService svc({1, false, {}, {token, "second-token"}});
    const int port = svc.port();
    auto none = raw_request(port, get("/jobs"));
    CHECK(raw_status(none) == 401);
    CHECK(raw_header(none, "WWW-Authenticate") == "Bearer realm=\"sphdrop\"");
    CHECK(raw_header(none, "Content-Type") == "application/problem+json");
    auto wrong = raw_request(port, get("/jobs", "Authorization: Bearer " + token + "x\r\n"));
    CHECK(raw_status(wrong) == 401);
    CHECK(raw_header(wrong, "WWW-Authenticate").find("invalid_token") != std::string::npos);
    CHECK(raw_status(raw_request(port, get("/jobs", "Authorization: Basic " + token + "\r\n"))) == 401);
    CHECK(raw_status(raw_request(port, get("/", "Authorization: Bearer " + token.substr(0, 5) + "\r\n"))) == 401);
    CHECK(raw_status(raw_request(port, post(kExec, "{\"inputs\": {}}"))) == 401);
    CHECK(raw_status(raw_request(port, get("/openapi.json"))) == 401);
    CHECK(raw_status(raw_request(port, get("/health"))) == 200);
    CHECK(raw_status(raw_request(port, get("/jobs", "Authorization: Bearer " + token + "\r\n"))) == 200);
    CHECK(raw_status(raw_request(port, get("/jobs", "Authorization: bearer second-token\r\n"))) == 200);
    auto c = svc.client();  // sends the first token
    const std::string id = submit(c, {{"time", {{"steps", 10}}}, {"initial", {{"lattice", {6, 6}}}}});
    CHECK(parse_body(c.Get(("/jobs/" + id).c_str()))["jobID"] == id);
    const json info = parse_body(c.Get("/service-info"));
    CHECK(info["auth"]["required"] == true);
    CHECK(parse_body(c.Get("/openapi.json"))["components"]["securitySchemes"].contains("bearer"));
  }
  jobs::set_log_sink(nullptr);
  REQUIRE(log.size() > 10);  // one line per request was written
  for (const auto& line : log) {
    INFO(line);
    CHECK(line.find(token) == std::string::npos);
    CHECK(line.find("second-token") == std::string::npos);
  }
}

TEST_CASE("token comparison is exact", "[auth]") {
  auto t = server::TokenSet::from_tokens({"abc", "defgh"});
  CHECK(t.authenticate("Bearer abc") == std::optional<std::string>("token-1"));
  CHECK(t.authenticate("Bearer defgh") == std::optional<std::string>("token-2"));
  CHECK_FALSE(t.authenticate("Bearer ab"));
  CHECK_FALSE(t.authenticate("Bearer abcd"));
  CHECK_FALSE(t.authenticate("Bearer "));
  CHECK_FALSE(t.authenticate("abc"));
  CHECK(server::constant_time_equal("same", "same"));
  CHECK_FALSE(server::constant_time_equal("same", "sane"));
  CHECK_FALSE(server::constant_time_equal("same", "same+"));
}
