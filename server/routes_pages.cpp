// Route group: the HTML pages (attached to the JSON routes of the same resources: the landing
// page, the process list and descriptions, the job list and a job's status), the pages' script
// and style sheet, and /presets (the example configurations the submission form offers).
#include "server/api_context.h"
#include "server/input_schema.h"
#include "server/html.h"
#include "server/http_util.h"
#include "server/openapi.h"
#include "server/pages.h"
#include "server/static_assets.h"
#include "server/sweep_documents.h"
#include "sweep/sweep_spec.h"

#include <algorithm>
#include <filesystem>

namespace sphdrop::server {

namespace {

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

constexpr std::uintmax_t kMaxPresetBytes = 256 * 1024;
constexpr std::size_t kMaxPresets = 200;

void landing(ApiContext& ctx, const Request& req, Response& res) {
  const auto c = ctx.svc.counts();
  html::send_page(res, 200, pages::landing(landing_page(ctx.base(req)),
                                           {{"accepted", c.accepted}, {"running", c.running}}));
}

void processes(ApiContext& ctx, const Request& req, Response& res) {
  html::send_page(res, 200, pages::processes(process_list(ctx.base(req))));
}

void process(ApiContext& ctx, const Request& req, Response& res) {
  const std::string id = req.matches[1];
  if (id == jobs::JobService::kProcessId)
    return html::send_page(res, 200, pages::process(process_description(ctx.base(req))));
  if (id == jobs::JobService::kSweepProcessId)
    return html::send_page(res, 200, pages::process(sweep_process_description(ctx.base(req), service_input_schema_oas30())));
  html::send_page(res, 404, pages::not_found("process " + id + " does not exist"));
}

void job_list(ApiContext& ctx, const Request& req, Response& res) {
  jobs::ListQuery q(ctx.viewer(req));
  q.limit = 100;
  const std::string b = ctx.base(req);
  json list = json::array();
  for (const auto& j : ctx.svc.list(q).jobs) list.push_back(ctx.status_of(j, b));
  html::send_page(res, 200, pages::jobs({{"jobs", list}}));
}

void job(ApiContext& ctx, const Request& req, Response& res) {
  const std::string id = req.matches[1];
  std::optional<jobs::JobRecord> record;
  if (jobs::is_job_id(id)) record = ctx.svc.get(id, ctx.viewer(req));
  if (!record) return html::send_page(res, 404, pages::not_found("job " + id + " does not exist"));
  html::send_page(res, 200, pages::job(ctx.status_of(*record, ctx.base(req))));
}

/// The example configurations of the presets folder: run configurations (kind "run") and
/// sweep documents (kind "sweep") that are valid as they stand; anything else is left out.
json presets(const fs::path& dir, std::size_t max_sweep_points) {
  json list = json::array();
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return list;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".json" && e.file_size(ec) <= kMaxPresetBytes)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    if (list.size() >= kMaxPresets) break;
    json doc;
    try {
      doc = config::read_json_file(f.string());
    } catch (const std::exception&) {
      continue;
    }
    const bool sweep = sweep::is_sweep_document(doc);
    const bool valid = sweep ? sweep::check_sweep(doc, max_sweep_points).empty() : config::validate(doc).empty();
    // the service refuses server paths: presets that start from a checkpoint file are not offered
    const bool from_file = doc.dump().find("from_checkpoint\":\"") != std::string::npos;
    if (valid && !from_file)
      list.push_back({{"name", f.stem().string()}, {"kind", sweep ? "sweep" : "run"}, {"inputs", doc}});
  }
  return list;
}

void asset(Response& res, std::string_view body, const char* type) {
  res.set_header("Cache-Control", "max-age=300");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(std::string(body), type);
}

}  // namespace

void add_page_routes(ApiContext& ctx) {
  RouteTable& t = ctx.routes;
  t.attach_html("getLandingPage", with_context(ctx, &landing));
  t.attach_html("getProcesses", with_context(ctx, &processes));
  t.attach_html("getProcessDescription", with_context(ctx, &process));
  t.attach_html("getJobs", with_context(ctx, &job_list));
  t.attach_html("getStatus", with_context(ctx, &job));
  t.add(Route::get("/static/sphdrop.js", "getPageScript", "The HTML pages' script")
            .without_auth()
            .response("200", {{"description", "text/javascript"}})
            .handled_by([](const Request&, Response& res) { asset(res, assets::kScript, "text/javascript; charset=utf-8"); }));
  t.add(Route::get("/static/sphdrop.css", "getPageStyle", "The HTML pages' style sheet")
            .without_auth()
            .response("200", {{"description", "text/css"}})
            .handled_by([](const Request&, Response& res) { asset(res, assets::kStyleSheet, "text/css; charset=utf-8"); }));
  t.add(Route::get("/presets", "getPresets", "Example configurations (run configurations and sweeps) for the submission form")
            .response("200", oas::json_response("presets", {{"type", "object"}}))
            .handled_by([&ctx](const Request&, Response& res) {
              send_json(res, 200, {{"presets", presets(ctx.opt.presets_dir,
                                                       static_cast<std::size_t>(ctx.svc.limits().max_sweep_points))}});
            }));
}

}  // namespace sphdrop::server
