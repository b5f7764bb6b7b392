// The HTTP layer's parts on their own: JSON bodies under a nesting limit, RFC 3339 times, the
// OpenAPI 3.0 schema conversion, Range numbers, the exposition format, the start-up warning.
#include "jobs/log.h"
#include "live_service.h"
#include "server/guarded_server.h"
#include "server/http_util.h"
#include "server/input_schema.h"
#include "server/json_body.h"
#include "server/metrics.h"

#include <catch2/catch.hpp>

#include <mutex>

using namespace sphdrop;
using server::JsonBodyError;
using nlohmann::json;

namespace {

std::string nested_objects(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{\"a\":";
  s += "1";
  for (int i = 0; i < depth; ++i) s += "}";
  return s;
}

}  // namespace

TEST_CASE("JSON bodies: the nesting limit is exact and the pointer names the place", "[http][json]") {
  json out;
  JsonBodyError err;
  CHECK(server::parse_json_body(nested_objects(32), 32, out, err));
  CHECK(out["a"]["a"]["a"].is_object());
  CHECK_FALSE(server::parse_json_body(nested_objects(33), 32, out, err));
  CHECK(err.too_deep);
  std::string expect;
  for (int i = 0; i < 32; ++i) expect += "/a";
  CHECK(err.pointer == expect);

  JsonBodyError e2;
  CHECK_FALSE(server::parse_json_body(R"({"x/y": [0, {"k~": [[[1]]]}]})", 4, out, e2));
  CHECK(e2.too_deep);
  CHECK(e2.pointer == "/x~1y/1/k~0/0");  // RFC 6901 escaping, array indices counted

  JsonBodyError e3;
  CHECK_FALSE(server::parse_json_body("{\"a\": [1, 2,]}", 32, out, e3));
  CHECK_FALSE(e3.too_deep);
  CHECK(e3.pointer.empty());
  CHECK(e3.pointer_detail == "not valid JSON at byte 13");
  JsonBodyError e4;
  CHECK_FALSE(server::parse_json_body("{\"a\": 1e999}", 32, out, e4));  // out of range
  CHECK_FALSE(e4.too_deep);
  // 10^6 levels: refused in one pass that builds nothing (no recursion anywhere)
  JsonBodyError e5;
  CHECK_FALSE(server::parse_json_body(std::string(1'000'000, '['), 32, out, e5));
  CHECK(e5.too_deep);
}

TEST_CASE("RFC 3339 date-times read back what format_time writes", "[http]") {
  for (jobs::Millis t : {0LL, 951782400000LL, 1700000000000LL, 4102444799000LL, 1709164800000LL}) {
    INFO(jobs::format_time(t));
    CHECK(server::parse_rfc3339(jobs::format_time(t)) == t);
  }
  bool fraction = true;
  CHECK(server::parse_rfc3339("2024-02-29T12:00:00Z", &fraction) == 1709208000000LL);
  CHECK_FALSE(fraction);
  CHECK(server::parse_rfc3339("2024-02-29T13:00:00.250+01:00", &fraction) == 1709208000250LL);
  CHECK(fraction);
  CHECK(server::parse_rfc3339("2024-02-29t11:30:00-00:30") == 1709208000000LL);
  for (const char* bad : {"", "2024-02-30T00:00:00Z", "2023-02-29T00:00:00Z", "2024-13-01T00:00:00Z",
                          "2024-01-01T24:00:00Z", "2024-01-01 00:00:00Z", "2024-01-01T00:00:00",
                          "2024-01-01T00:00:00.Z", "2024-01-01T00:00:00+0100", "yesterday",
                          "2024-01-01T00:00:00Zjunk"})
    CHECK_FALSE(server::parse_rfc3339(bad));
}

TEST_CASE("JSON Schema becomes OpenAPI 3.0 Schema Objects", "[http][openapi]") {
  const json in = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                   {"type", "object"},
                   {"properties",
                    {{"name", {{"type", {"string", "null"}}, {"default", nullptr}}},
                     {"mode", {{"type", {"string", "null"}}, {"enum", {"a", "b"}}}},
                     {"x", {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", 5}}},
                     {"y", {{"type", "number"}, {"exclusiveMaximum", 3}, {"maximum", 5}}},
                     {"z", {{"type", "number"}, {"exclusiveMinimum", 1}, {"minimum", 2}}},
                     {"c", {{"const", 7}, {"examples", {7, 8}}}},
                     {"either", {{"type", {"string", "integer"}}}},
                     {"list", {{"type", "array"}, {"items", {{"type", {"integer", "null"}}}}}}}}};
  const json o = server::to_openapi30(in);
  CHECK_FALSE(o.contains("$schema"));
  const json& p = o["properties"];
  CHECK(p["name"] == json({{"type", "string"}, {"nullable", true}, {"default", nullptr}}));
  CHECK(p["mode"]["enum"] == json({"a", "b", nullptr}));
  CHECK(p["x"] == json({{"type", "number"}, {"minimum", 0}, {"exclusiveMinimum", true}, {"maximum", 5}}));
  CHECK(p["y"] == json({{"type", "number"}, {"maximum", 3}, {"exclusiveMaximum", true}}));
  CHECK(p["z"] == json({{"type", "number"}, {"minimum", 2}}));  // the inclusive bound is tighter
  CHECK(p["c"] == json({{"enum", {7}}, {"example", 7}}));
  CHECK(p["either"] == json({{"anyOf", {{{"type", "string"}}, {{"type", "integer"}}}}}));
  CHECK(p["list"]["items"] == json({{"type", "integer"}, {"nullable", true}}));

  // the service's own input schema: no type arrays, no numeric exclusive bounds, no from_checkpoint
  const json s = server::service_input_schema_oas30();
  std::function<void(const json&)> walk = [&](const json& n) {  // over subschemas only
    if (n.contains("type")) CHECK(n["type"].is_string());
    if (n.contains("exclusiveMinimum")) CHECK(n["exclusiveMinimum"].is_boolean());
    if (n.contains("properties"))
      for (const auto& sub : n["properties"]) walk(sub);
    if (n.contains("items")) walk(n["items"]);
  };
  walk(s);
  CHECK_FALSE(s["properties"]["initial"]["properties"].contains("from_checkpoint"));
  CHECK(config::json_schema()["properties"]["initial"]["properties"].contains("from_checkpoint"));
}

TEST_CASE("Range numbers beyond 64 bits are clamped in the request head only", "[http][range]") {
  std::string head =
      "GET /x HTTP/1.1\r\nRange: bytes=0-99999999999999999999, 5-7\r\nX-Other: 123456789012345678901\r\n"
      "range: bytes=123456789012345678901234-\r\n\r\n";
  server::clamp_range_numbers(head);
  CHECK(head ==
        "GET /x HTTP/1.1\r\nRange: bytes=0-999999999999999999, 5-7\r\nX-Other: 123456789012345678901\r\n"
        "range: bytes=999999999999999999-\r\n\r\n");
  std::string small = "GET / HTTP/1.1\r\nRange: bytes=0-999999999999999999\r\n\r\n";
  const std::string before = small;
  server::clamp_range_numbers(small);
  CHECK(small == before);
}

TEST_CASE("exposition-format numbers and labels", "[http][metrics]") {
  using namespace server::prom;
  CHECK(number(3) == "3");
  CHECK(number(0.0005) == "0.0005");
  CHECK(number(0.1) == "0.1");
  CHECK(number(1e300) == "1e+300");
  for (double v : {1.0 / 3, 2.0 / 3e-7, 6.02214076e23, -1.5e-300, 0.1 + 0.2})  // shortest exact
    CHECK(std::strtod(number(v).c_str(), nullptr) == v);
  CHECK(number(0.1 + 0.2) == "0.30000000000000004");
  CHECK(number(std::numeric_limits<double>::infinity()) == "+Inf");
  CHECK(number(std::nan("")) == "NaN");
  CHECK(label("a\"b\\c\nd") == "a\\\"b\\\\c\\nd");
  server::HttpMetrics m;
  m.observe("/jobs", "GET", 200, 0.0007);
  m.observe("/jobs", "GET", 200, 20);
  std::string out;
  m.write(out);
  CHECK(out.find("sphdrop_http_requests_total{route=\"/jobs\",method=\"GET\",status=\"200\"} 2\n") !=
        std::string::npos);
  CHECK(out.find("le=\"0.0005\"} 0\n") != std::string::npos);
  CHECK(out.find("le=\"0.001\"} 1\n") != std::string::npos);
  CHECK(out.find("le=\"10\"} 1\n") != std::string::npos);
  CHECK(out.find("le=\"+Inf\"} 2\n") != std::string::npos);
  CHECK(out.find("_count{route=\"/jobs\",method=\"GET\"} 2\n") != std::string::npos);
}

TEST_CASE("binding a non-loopback address without tokens warns at start-up", "[http]") {
  std::mutex m;
  std::vector<std::string> log;
  jobs::set_log_sink([&](const std::string& line) {
    std::lock_guard<std::mutex> lock(m);
    log.push_back(line);
  });
  auto warnings = [&] {
    std::lock_guard<std::mutex> lock(m);
    long n = 0;
    for (const auto& l : log) n += l.find("warning: listening on") != std::string::npos;
    log.clear();
    return n;
  };
  testing::TempDir dir("warn");
  jobs::SqliteJobStore store(dir.path() / "jobs.db");
  jobs::ArtifactStore artifacts(dir.path() / "jobs");
  jobs::JobService svc(store, artifacts, {});
  auto bind = [&](const std::string& host, std::vector<std::string> tokens) {
    server::ServerOptions o;
    o.host = host;
    o.port = 0;
    o.tokens = server::TokenSet::from_tokens(std::move(tokens));
    server::HttpServer http(svc, o, {});
    http.bind();
  };
  bind("0.0.0.0", {});
  CHECK(warnings() == 1);
  bind("0.0.0.0", {"a-token"});
  CHECK(warnings() == 0);
  bind("127.0.0.1", {});
  CHECK(warnings() == 0);
  jobs::set_log_sink(nullptr);
  CHECK(server::is_loopback("::1"));
  CHECK(server::is_loopback("127.0.0.2"));
  CHECK_FALSE(server::is_loopback("::"));
  CHECK_FALSE(server::is_loopback("10.0.0.1"));
}
