// The HTML pages: escaping of everything a client can put into a document (tags, messages,
// failure reasons, ids), no inline code, content negotiation, and JSON staying the default.
#include "server/html.h"
#include "server/pages.h"
#include "server/route_table.h"

#include "live_service.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using server::json;

namespace {

const std::string kHostile = "<script>alert(1)</script><img src=x onerror=alert(2)>\"'&";

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

httplib::Request request_with(const std::string& accept, const std::string& f = "") {
  httplib::Request req;
  if (!accept.empty()) req.headers.emplace("Accept", accept);
  if (!f.empty()) req.params.emplace("f", f);
  return req;
}

}  // namespace

TEST_CASE("escape covers the five characters of markup", "[pages]") {
  CHECK(server::html::escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&#39;");
  CHECK(server::html::escape("plain t = 650, k = 0.9 \xCE\xB5") == "plain t = 650, k = 0.9 \xCE\xB5");
}

TEST_CASE("hostile text in a job's documents is shown as text, never as markup", "[pages]") {
  const json status = {{"jobID", "0123456789abcdef"},
                       {"processID", "sph-drop"},
                       {"status", "failed"},
                       {"message", kHostile},
                       {"progress", 42},
                       {"tags", {{kHostile, kHostile}}},
                       {"failure", {{"kind", "numerical"}, {"reason", kHostile}}},
                       {"sim", {{"step", 10}, {"total_steps", 100}}}};
  const std::string page = server::pages::job(status);
  CHECK(count(page, "<script") == 1);  // ours: <script src="/static/sphdrop.js">
  CHECK(page.find("<script src=\"/static/sphdrop.js\"></script>") != std::string::npos);
  CHECK(page.find("<img src=x") == std::string::npos);
  CHECK(page.find("onerror=alert") != std::string::npos);  // as text...
  CHECK(page.find("&lt;img src=x onerror=alert(2)&gt;&quot;&#39;&amp;") != std::string::npos);  // ...escaped
  CHECK(page.find(" on") == page.find(" onerror=alert"));  // no event-handler attribute of ours either
  CHECK(page.find("style=") == std::string::npos);
  CHECK(page.find("<progress id=\"progress\" max=\"100\" value=\"42\">") != std::string::npos);

  const json list = {{"jobs", json::array({status})}};
  const std::string jobs = server::pages::jobs(list);
  CHECK(count(jobs, "<script") == 1);
  CHECK(jobs.find("&lt;script&gt;alert(1)&lt;/script&gt;") != std::string::npos);

  // an id that is not one of ours (the page is only made for stored jobs, but still)
  json odd = status;
  odd["jobID"] = "\"><script>x</script>";
  CHECK(count(server::pages::job(odd), "<script") == 1);
  CHECK(count(server::pages::not_found(kHostile), "<script") == 1);
}

TEST_CASE("a sweep's page lists its children; a process page has the form", "[pages]") {
  const json sweep = {{"jobID", "00000000000000aa"}, {"processID", "sph-drop-sweep"}, {"status", "running"},
                      {"progress", 50}, {"message", "1 of 2 points done"},
                      {"sweep", {{"points", 2}, {"counts", {{"successful", 1}, {"running", 1}}},
                                 {"children", json::array({{{"jobID", "00000000000000b1"}, {"point", "p01"},
                                                            {"label", "kernel.adke.k=0.8"}, {"status", "successful"},
                                                            {"progress", 100}},
                                                           {{"jobID", "00000000000000b2"}, {"point", "p02"},
                                                            {"label", kHostile}, {"status", "running"},
                                                            {"progress", 0}}})}}}};
  const std::string page = server::pages::job(sweep);
  CHECK(page.find("data-page=\"sweep\"") != std::string::npos);
  CHECK(page.find("<a href=\"/jobs/00000000000000b2\">") != std::string::npos);
  CHECK(page.find("id=\"sheet\"") != std::string::npos);
  CHECK(count(page, "<script") == 1);

  const std::string form = server::pages::process({{"id", "sph-drop"}, {"title", "SPH liquid drop"}});
  CHECK(form.find("<form id=\"submit-form\"") != std::string::npos);
  CHECK(form.find("<select id=\"preset\"") != std::string::npos);
  CHECK(form.find("<code>kernel.adke.k</code>") != std::string::npos);  // the inputs table
}

TEST_CASE("content negotiation: f= decides, else Accept; JSON by default", "[pages]") {
  using server::wants_html;
  CHECK(wants_html(request_with("text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8")));
  CHECK_FALSE(wants_html(request_with("")));
  CHECK_FALSE(wants_html(request_with("*/*")));
  CHECK_FALSE(wants_html(request_with("application/json")));
  CHECK_FALSE(wants_html(request_with("application/json, text/html;q=0.5")));
  CHECK_FALSE(wants_html(request_with("application/problem+json, text/html")));
  CHECK(wants_html(request_with("", "html")));
  CHECK_FALSE(wants_html(request_with("text/html", "json")));
}

TEST_CASE("the pages over HTTP: headers, negotiation, 404 pages, the assets", "[pages][http]") {
  testing::LiveService svc({1, true, {}, {}});
  auto c = svc.client();
  auto page = c.Get("/jobs", {{"Accept", "text/html"}});
  REQUIRE(page);
  CHECK(page->status == 200);
  CHECK(page->get_header_value("Content-Type") == "text/html; charset=utf-8");
  const std::string csp = page->get_header_value("Content-Security-Policy");
  CHECK(csp.find("script-src 'self'") != std::string::npos);
  CHECK(csp.find("unsafe-inline") == std::string::npos);
  CHECK(page->get_header_value("X-Content-Type-Options") == "nosniff");

  auto api = c.Get("/jobs");  // no Accept: JSON, as before
  REQUIRE(api);
  CHECK(api->get_header_value("Content-Type") == "application/json");
  CHECK(json::parse(api->body).contains("jobs"));
  auto forced = c.Get("/processes?f=html");
  CHECK(forced->get_header_value("Content-Type") == "text/html; charset=utf-8");
  CHECK(forced->body.find("sph-drop-sweep") != std::string::npos);

  auto missing = c.Get("/jobs/0123456789abcdef", {{"Accept", "text/html"}});
  CHECK(missing->status == 404);
  CHECK(missing->body.find("<h1>Not found</h1>") != std::string::npos);
  auto missing_json = c.Get("/jobs/0123456789abcdef");
  CHECK(missing_json->status == 404);
  CHECK(missing_json->get_header_value("Content-Type") == "application/problem+json");

  auto script = c.Get("/static/sphdrop.js");
  CHECK(script->status == 200);
  CHECK(script->get_header_value("Content-Type") == "text/javascript; charset=utf-8");
  CHECK(script->body.find("textContent") != std::string::npos);
  CHECK(script->body.find("innerHTML") == std::string::npos);  // text only, never markup
  CHECK(c.Get("/static/sphdrop.css")->status == 200);

  const json api_doc = json::parse(c.Get("/openapi.json")->body);
  CHECK(api_doc["paths"]["/jobs/{jobID}"]["get"]["responses"]["200"]["content"].contains("text/html"));
  CHECK(api_doc["paths"].contains("/jobs/{jobID}/outputs.zip"));
  CHECK(api_doc["paths"].contains("/presets"));
}
