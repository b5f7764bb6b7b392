// The route table: path templates, refusals of a malformed table, and the agreement between
// what the server registers and what /openapi.json documents (both ways, and every documented
// operation really routed).
#include "live_service.h"
#include "server/route_table.h"

#include <catch2/catch.hpp>

#include <set>

using namespace sphdrop;
using namespace sphdrop::testing;
using server::Route;
using server::RouteTable;

namespace {

Route trivial(const std::string& method, const std::string& path, const std::string& op) {
  return Route::make(method, path, op, "test")
      .response("200", {{"description", "ok"}})
      .handled_by([](const httplib::Request&, httplib::Response&) {});
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

TEST_CASE("path templates become OpenAPI paths and routing patterns", "[http][routes]") {
  CHECK(RouteTable::document_path("/jobs/{jobID}/outputs/{name:.+}") == "/jobs/{jobID}/outputs/{name}");
  CHECK(RouteTable::routing_pattern("/jobs/{jobID}/outputs/{name:.+}") == "/jobs/([^/]+)/outputs/(.+)");
  CHECK(RouteTable::routing_pattern("/openapi.json") == "/openapi\\.json");
  RouteTable t;
  t.add(trivial("GET", "/jobs/{jobID}", "a"));
  t.add(trivial("DELETE", "/jobs/{jobID}", "b"));
  t.add(trivial("GET", "/jobs/{jobID}/outputs/{name:.+}", "c"));
  REQUIRE(t.find("GET", "/jobs/abc") != nullptr);
  CHECK(t.find("GET", "/jobs/abc")->operation_id == "a");
  CHECK(t.find("GET", "/jobs/abc/outputs/frames/f.png")->operation_id == "c");
  CHECK(t.find("POST", "/jobs/abc") == nullptr);
  CHECK(t.find("GET", "/jobs/a/b") == nullptr);
  CHECK(t.find("GET", "/openapiXjson") == nullptr);
  CHECK(t.methods_at("/jobs/abc") == std::vector<std::string>{"DELETE", "GET"});
  CHECK(t.methods_at("/nothing").empty());
  const json paths = t.openapi_paths();
  CHECK(paths["/jobs/{jobID}"].contains("get"));
  CHECK(paths["/jobs/{jobID}"].contains("delete"));
  CHECK(paths["/jobs/{jobID}/outputs/{name}"]["get"]["operationId"] == "c");
}

TEST_CASE("a malformed route table is refused at start-up", "[http][routes]") {
  RouteTable t;
  t.add(trivial("GET", "/jobs/{jobID}", "a"));
  CHECK_THROWS_AS(t.add(trivial("GET", "/jobs/{id}", "other")), std::logic_error);  // same path
  CHECK_THROWS_AS(t.add(trivial("POST", "/jobs", "a")), std::logic_error);          // same operation
  CHECK_THROWS_AS(t.add(trivial("BREW", "/coffee", "brew")), std::logic_error);
  CHECK_THROWS_AS(t.add(trivial("GET", "jobs", "relative")), std::logic_error);
  CHECK_THROWS_AS(t.add(trivial("GET", "/jobs/{jobID", "unclosed")), std::logic_error);
  CHECK_THROWS(t.add(trivial("GET", "/bad/{x:(}", "badregex")));
  CHECK_THROWS_AS(t.add(Route::get("/undocumented", "u", "no responses")
                            .handled_by([](const httplib::Request&, httplib::Response&) {})),
                  std::logic_error);
  CHECK_THROWS_AS(t.add(Route::get("/unhandled", "h", "no handler").response("200", {})),
                  std::logic_error);
  CHECK(t.routes().size() == 1);
}

TEST_CASE("every registered route is in /openapi.json and every documented operation is served",
          "[http][routes]") {
  LiveService svc({1, false, {}, {}});  // workers idle: the job stays accepted
  auto c = svc.client();
  const std::string job = submit(c, {{"time", {{"steps", 10}}}, {"initial", {{"lattice", {6, 6}}}}});
  const json api = parse_body(c.Get("/openapi.json"));
  const json& paths = api["paths"];

  std::set<std::pair<std::string, std::string>> registered, documented;
  for (const auto& r : svc.routes().routes()) {
    const std::string path = RouteTable::document_path(r.path);
    registered.insert({lower(r.method), path});
    INFO(r.method << " " << path);
    REQUIRE(paths.contains(path));
    REQUIRE(paths[path].contains(lower(r.method)));
    CHECK(paths[path][lower(r.method)]["operationId"] == r.operation_id);
    json responses = r.responses;  // a route with an HTML page also documents text/html
    if (r.html) responses["200"]["content"]["text/html"] = {{"schema", {{"type", "string"}}}};
    CHECK(paths[path][lower(r.method)]["responses"] == responses);
  }
  for (auto p = paths.begin(); p != paths.end(); ++p)
    for (auto m = p->begin(); m != p->end(); ++m) documented.insert({m.key(), p.key()});
  CHECK(registered == documented);
  CHECK(registered.size() >= 13);

  // each documented operation reaches a handler: never the library's "no such route"
  auto fill = [&](std::string path) {
    for (const auto& [param, value] : std::vector<std::pair<std::string, std::string>>{
             {"{jobID}", job}, {"{processID}", "sph-drop"}, {"{name}", "energy.csv"}})
      for (auto at = path.find(param); at != std::string::npos; at = path.find(param))
        path.replace(at, param.size(), value);
    return path;
  };
  for (const auto& [method, path] : documented) {
    const std::string target = fill(path);
    INFO(method << " " << target);
    httplib::Result r = method == "get"      ? c.Get(target.c_str())
                        : method == "delete" ? c.Delete(target.c_str())
                                             : c.Post(target.c_str(), "{}", "application/json");
    REQUIRE(r);
    const json body = json::parse(r->body, nullptr, false);
    const bool unrouted = body.is_object() && body.contains("type") &&
                          body["type"] == "/problems/not-found";
    CHECK_FALSE(unrouted);
  }
  // and the probe can tell: a path outside the table is the library's 404
  const json none = parse_body(c.Get(("/jobs/" + job + "/nothing").c_str()));
  CHECK(none["type"] == "/problems/not-found");
}
