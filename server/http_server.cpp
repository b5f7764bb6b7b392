#include "server/http_server.h"

#include "jobs/log.h"
#include "server/documents.h"

#include <httplib.h>

#include <sys/socket.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace sphdrop::server {

namespace {

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;
using Handled = httplib::Server::HandlerResponse;
using Clock = std::chrono::steady_clock;
using jobs::JobRecord;
using jobs::JobStatus;

const char* const kJson = "application/json";
const char* const kProblem = "application/problem+json";

// Start of the request being served on this thread (set by the pre-routing gate), for the log.
thread_local Clock::time_point t_start;
thread_local bool t_timed = false;

std::string to_text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string ogc_type(const char* name) { return std::string(ogc::kExceptions) + name; }
std::string our_type(const char* name) { return std::string("/problems/") + name; }

/// Printable form of client-controlled text for log lines (no control bytes, bounded length).
std::string loggable(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 300)) {
    if (c < 0x20 || c == 0x7f || c == '"' || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return s.size() > 300 ? out + "..." : out;
}

void send_json(Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(to_text(body), kJson);
}

void send_problem(Response& res, int status, const std::string& type, const std::string& title,
                  const std::string& detail, const std::string& instance = "",
                  const json& extra = json()) {
  json p = {{"type", type}, {"title", title}, {"status", status}, {"detail", detail}};
  if (!instance.empty()) p["instance"] = instance;
  if (extra.is_object()) p.update(extra);
  res.status = status;
  res.set_content(to_text(p), kProblem);
}

// cpp-httplib applies `req.ranges` to whatever body the handler produced, including error
// documents and JSON. The Request object is owned (non-const) by the library; the handler API
// only exposes it as const, so ranges are normalised or dropped through const_cast.
httplib::Ranges& ranges_of(const Request& req) { return const_cast<httplib::Ranges&>(req.ranges); }

bool is_download_path(const std::string& path) {
  return path.rfind("/jobs/", 0) == 0 && path.find("/outputs/") != std::string::npos;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::optional<long long> parse_integer(const std::string& s) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  long long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

/// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

json pointer_errors(const std::vector<config::Problem>& problems) {
  json errors = json::array();
  for (const auto& p : problems) errors.push_back({{"pointer", p.pointer}, {"detail", p.detail}});
  return errors;
}

/// httplib::Server with access to its listening socket: 0.11.4 listens with a compiled-in
/// backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG), so a burst of pollers overflows it and the kernel
/// drops SYNs, which clients retry only after 1 s. Linux lets listen() be called again on a
/// listening socket to enlarge the backlog.
class Listener : public httplib::Server {
 public:
  void widen_backlog(int backlog) {
    const auto fd = svr_sock_.load();
    if (fd != INVALID_SOCKET) ::listen(fd, backlog);
  }
};

}  // namespace

struct HttpServer::Impl {
  jobs::JobService& svc;
  ServerOptions opt;
  WorkerFacts workers;
  Listener http;
  int port = -1;
  std::thread thread;
  std::atomic<bool> listening{false};
  std::atomic<bool> listen_returned{false};

  Impl(jobs::JobService& s, ServerOptions o, WorkerFacts w)
      : svc(s), opt(std::move(o)), workers(std::move(w)) {
    install();
  }

  // ---------------------------------------------------------------------------------------
  std::string base(const Request& req) const {
    if (!opt.base_url.empty()) return opt.base_url;
    const std::string host = req.get_header_value("Host");
    bool ok = !host.empty() && host.size() < 256;
    for (unsigned char c : host)
      if (!(std::isalnum(c) || c == '.' || c == '-' || c == ':' || c == '[' || c == ']')) ok = false;
    return "http://" + (ok ? host : opt.host + ":" + std::to_string(port));
  }

  /// Runs before the body is read: refuses what the payload limit cannot see (chunked or
  /// compressed bodies, a large Content-Length) and unauthenticated requests.
  Handled gate(const Request& req, Response& res) {
    t_start = Clock::now();
    t_timed = true;
    auto refuse = [&](int status, const char* type, const char* title, const std::string& detail) {
      ranges_of(req).clear();
      send_problem(res, status, our_type(type), title, detail, req.path);
      // The unread body is still on the wire: tell the client this connection is done.
      res.set_header("Connection", "close");
      return Handled::Handled;
    };
    if (req.has_header("Transfer-Encoding"))
      return refuse(411, "length-required", "Length required",
                    "chunked request bodies are not accepted; send the body with Content-Length");
    if (req.has_header("Content-Encoding"))
      return refuse(415, "unsupported-content-encoding", "Unsupported media type",
                    "compressed request bodies (Content-Encoding) are not accepted");
    if (req.has_header("Content-Length")) {
      const auto n = parse_integer(trim(req.get_header_value("Content-Length")));
      if (!n) return refuse(400, "bad-request", "Bad request", "invalid Content-Length");
      if (static_cast<unsigned long long>(*n) > svc.limits().max_body_bytes)
        return refuse(413, "payload-too-large", "Payload too large",
                      "the request body has " + std::to_string(*n) + " bytes; the limit is " +
                          std::to_string(svc.limits().max_body_bytes));
    }
    if (opt.tokens.enabled() && req.path != "/health") {
      const std::string auth = req.get_header_value("Authorization");
      if (!opt.tokens.authenticate(auth)) {
        ranges_of(req).clear();
        send_problem(res, 401, our_type("unauthorized"), "Unauthorized",
                     auth.empty() ? "this service needs Authorization: Bearer <token>"
                                  : "the bearer token is not valid",
                     req.path);
        res.set_header("WWW-Authenticate", auth.empty() ? "Bearer realm=\"sphdrop\""
                                                        : "Bearer realm=\"sphdrop\", error=\"invalid_token\"");
        if (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0")
          res.set_header("Connection", "close");
        return Handled::Handled;
      }
    }
    if (!req.ranges.empty() && !is_download_path(req.path)) ranges_of(req).clear();
    return Handled::Unhandled;
  }

  std::string principal(const Request& req) const {
    if (!opt.tokens.enabled()) return "anonymous";
    return opt.tokens.authenticate(req.get_header_value("Authorization")).value_or("anonymous");
  }

  void no_such_job(Response& res, const std::string& id, const Request& req) {
    send_problem(res, 404, ogc_type("no-such-job"), "No such job",
                 "job " + loggable(id) + " does not exist", req.path);
  }

  std::optional<JobRecord> find_job(const Request& req, Response& res) {
    const std::string id = req.matches[1];
    std::optional<JobRecord> job;
    if (jobs::is_job_id(id)) job = svc.get(id);
    if (!job) no_such_job(res, id, req);
    return job;
  }

  // ---------------------------------------------------------------------------------------
  void submit(const Request& req, Response& res) {
    if (std::string(req.matches[1]) != jobs::JobService::kProcessId)
      return send_problem(res, 404, ogc_type("no-such-process"), "No such process",
                          "process " + loggable(req.matches[1]) + " does not exist", req.path);
    const std::string ctype = lower(trim(req.get_header_value("Content-Type")));
    if (ctype.substr(0, ctype.find(';')) != "application/json")
      return send_problem(res, 415, our_type("unsupported-media-type"), "Unsupported media type",
                          "the body must be application/json, got '" +
                              loggable(req.get_header_value("Content-Type")) + "'",
                          req.path);
    json body;
    try {
      body = json::parse(req.body);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
      const auto* pe = dynamic_cast<const json::parse_error*>(&e);
      return send_problem(res, 400, our_type("invalid-json"), "Invalid JSON",
                          "the body is not valid JSON: " + std::string(e.what()), req.path,
                          {{"errors", json::array({{{"pointer", ""},
                                                    {"detail", pe ? "not valid JSON at byte " +
                                                                        std::to_string(pe->byte)
                                                                  : std::string(e.what())}}})}});
    }
    if (!body.is_object())
      return send_problem(res, 400, our_type("invalid-input"), "Invalid input",
                          "the body must be an object {\"inputs\": <run configuration>}", req.path,
                          {{"errors", json::array({{{"pointer", ""}, {"detail", "must be an object"}}})}});
    jobs::SubmitRequest sr;
    for (auto it = body.begin(); it != body.end(); ++it) {
      const std::string& k = it.key();
      if (k == "inputs" || k == "tags" || k == "outputs") continue;
      if (k == "response") {
        if (!(it->is_string() && it->get<std::string>() == "document"))
          sr.envelope_problems.push_back({"/response", "only \"document\" is supported"});
      } else if (k == "subscriber") {
        sr.envelope_problems.push_back({"/subscriber", "callbacks are not supported; poll the job"});
      } else {
        sr.envelope_problems.push_back({"/" + pointer_token(k), "unknown member"});
      }
    }
    if (req.has_header("Idempotency-Key")) {
      const std::string key = req.get_header_value("Idempotency-Key");
      bool ok = !key.empty() && key.size() <= 255;
      for (unsigned char c : key)
        if (c < 0x21 || c > 0x7e) ok = false;
      if (!ok)
        return send_problem(res, 400, our_type("invalid-idempotency-key"), "Invalid Idempotency-Key",
                            "the key must be 1 to 255 visible ASCII characters", req.path);
      sr.idempotency_key = key;
    }
    sr.inputs = body.value("inputs", json());
    sr.tags = body.value("tags", json());
    sr.principal = principal(req);

    const jobs::SubmitResponse out = svc.submit(sr);
    switch (out.kind) {
      case jobs::SubmitResponse::Kind::Created:
      case jobs::SubmitResponse::Kind::Replayed: {
        const std::string b = base(req);
        res.set_header("Location", b + "/jobs/" + out.job->id);
        if (lower(req.get_header_value("Prefer")).find("respond-async") != std::string::npos)
          res.set_header("Preference-Applied", "respond-async");
        if (out.kind == jobs::SubmitResponse::Kind::Replayed)
          res.set_header("Idempotency-Replayed", "true");
        return send_json(res, 201, status_info(*out.job, b));
      }
      case jobs::SubmitResponse::Kind::KeyConflict:
        return send_problem(res, 422, our_type("idempotency-key-reuse"), "Idempotency-Key reused",
                            "this Idempotency-Key was used with a different request body",
                            req.path);
      case jobs::SubmitResponse::Kind::QueueFull:
        res.set_header("Retry-After", std::to_string(svc.limits().retry_after_seconds));
        return send_problem(res, 503, our_type("queue-full"), "Queue full",
                            "the queue holds " + std::to_string(svc.limits().max_queued) +
                                " accepted jobs, the limit; retry later",
                            req.path);
      case jobs::SubmitResponse::Kind::Invalid:
        return send_problem(res, 400, our_type("invalid-input"), "Invalid input",
                            std::to_string(out.problems.size()) + " problem(s) in the request",
                            req.path, {{"errors", pointer_errors(out.problems)}});
    }
    throw std::logic_error("submit: unexpected outcome");
  }

  void list_jobs(const Request& req, Response& res) {
    jobs::ListQuery q;
    std::vector<config::Problem> problems;
    std::string next_query;
    if (req.has_param("limit")) {
      const auto v = parse_integer(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > 1000) problems.push_back({"limit", "must be an integer in [1, 1000]"});
      else q.limit = static_cast<int>(*v);
    }
    if (req.has_param("cursor")) {
      const std::string c = req.get_param_value("cursor");
      const auto v = c.size() > 1 && c[0] == 's' ? parse_integer(c.substr(1)) : std::nullopt;
      if (!v) problems.push_back({"cursor", "not a cursor of this service"});
      else q.before_seq = *v;
    }
    bool empty_result = false;
    std::string status_filter;
    for (size_t i = 0; i < req.get_param_value_count("status"); ++i) {
      std::stringstream ss(req.get_param_value("status", i));
      std::string item;
      while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        const auto st = jobs::parse_status(item);
        if (!st) problems.push_back({"status", "unknown status '" + loggable(item) +
                                                   "' (accepted, running, successful, failed, dismissed)"});
        else q.statuses.push_back(*st);
        status_filter += (status_filter.empty() ? "" : ",") + item;
      }
    }
    if (req.has_param("processID")) {
      q.process_id = req.get_param_value("processID");
      if (*q.process_id != jobs::JobService::kProcessId) empty_result = true;
    }
    if (req.has_param("type") && req.get_param_value("type") != "process") empty_result = true;
    if (!problems.empty()) {
      json errors = json::array();
      for (const auto& p : problems) errors.push_back({{"parameter", p.pointer}, {"detail", p.detail}});
      return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                          std::to_string(problems.size()) + " invalid query parameter(s)", req.path,
                          {{"errors", errors}});
    }
    const std::string b = base(req);
    jobs::ListPage page;
    if (!empty_result) page = svc.list(q);
    json list = json::array();
    for (const auto& j : page.jobs) list.push_back(status_info(j, b));
    std::string filters;
    if (!status_filter.empty()) filters += "&status=" + encode_query(status_filter);
    if (q.process_id) filters += "&processID=" + encode_query(*q.process_id);
    json links = json::array(
        {{{"href", b + "/jobs?limit=" + std::to_string(q.limit) + filters}, {"rel", "self"}, {"type", kJson}}});
    if (page.next_before)
      links.push_back({{"href", b + "/jobs?limit=" + std::to_string(q.limit) + "&cursor=s" +
                                    std::to_string(*page.next_before) + filters},
                       {"rel", "next"},
                       {"type", kJson}});
    send_json(res, 200, {{"jobs", list}, {"numberReturned", list.size()}, {"links", links}});
  }

  void job_status(const Request& req, Response& res) {
    const auto job = find_job(req, res);
    if (!job) return;
    if (!jobs::is_final(job->status)) res.set_header("Retry-After", "2");  // polling hint
    send_json(res, 200, status_info(*job, base(req)));
  }

  void dismiss(const Request& req, Response& res) {
    const std::string id = req.matches[1];
    auto job = svc.cancel(id);
    if (!job) return no_such_job(res, id, req);
    // The worker stops at its next step; give it a moment so that the answer is usually final.
    const auto deadline = Clock::now() + std::chrono::milliseconds(2000);
    while (job->status == JobStatus::Running && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
      if (auto now = svc.get(id)) job = now;
    }
    send_json(res, 200, status_info(*job, base(req)));
  }

  void results(const Request& req, Response& res) {
    const auto job = find_job(req, res);
    if (!job) return;
    switch (job->status) {
      case JobStatus::Accepted:
      case JobStatus::Running:
        return send_problem(res, 404, ogc_type("result-not-ready"), "Result not ready",
                            "job " + job->id + " is " + jobs::to_string(job->status) + " (" +
                                std::to_string(job->progress) + "%)",
                            req.path, {{"jobID", job->id}, {"progress", job->progress}});
      case JobStatus::Dismissed:
        return send_problem(res, 410, our_type("job-dismissed"), "Job dismissed",
                            "job " + job->id + " was dismissed; its outputs so far remain under " +
                                "/jobs/" + job->id + "/outputs",
                            req.path, {{"jobID", job->id}});
      case JobStatus::Failed: {
        const std::string kind = job->failure_kind.value_or("internal");
        const bool service_side = kind == "resource" || kind == "internal";
        const std::string type = "/problems/" + kind + "-failure";
        return send_problem(res, service_side ? 500 : 422, type, "Job failed (" + kind + ")",
                            job->failure_reason.value_or(job->message), req.path,
                            {{"jobID", job->id},
                             {"failure", {{"kind", kind},
                                          {"reason", job->failure_reason.value_or(job->message)}}}});
      }
      case JobStatus::Successful:
        return send_json(res, 200, results_document(*job, svc.artifacts().list(job->id), base(req)));
    }
  }

  void outputs(const Request& req, Response& res) {
    const auto job = find_job(req, res);
    if (!job) return;
    const std::string kind = req.has_param("kind") ? req.get_param_value("kind") : "";
    size_t limit = 1000;
    if (req.has_param("limit")) {
      const auto v = parse_integer(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > 10000)
        return send_problem(res, 400, our_type("invalid-parameter"), "Invalid parameter",
                            "limit must be an integer in [1, 10000]", req.path);
      limit = static_cast<size_t>(*v);
    }
    const std::string after = req.has_param("cursor") ? req.get_param_value("cursor") : "";
    const std::string b = base(req), href = b + "/jobs/" + job->id;
    json list = json::array();
    std::string last;
    bool more = false;
    for (const auto& e : svc.artifacts().list(job->id)) {
      if (!kind.empty() && e.kind != kind) continue;
      if (!after.empty() && e.name <= after) continue;
      if (list.size() == limit) {
        more = true;
        break;
      }
      list.push_back(output_entry(e, href));
      last = e.name;
    }
    std::string q = "?limit=" + std::to_string(limit) + (kind.empty() ? "" : "&kind=" + encode_query(kind));
    json links = json::array({{{"href", href + "/outputs" + q}, {"rel", "self"}, {"type", kJson}},
                              {{"href", href}, {"rel", "up"}, {"type", kJson}}});
    if (more)
      links.push_back({{"href", href + "/outputs" + q + "&cursor=" + encode_query(last)},
                       {"rel", "next"}, {"type", kJson}});
    send_json(res, 200, {{"jobID", job->id}, {"status", jobs::to_string(job->status)},
                         {"outputs", list}, {"links", links}});
  }

  void download(const Request& req, Response& res) {
    httplib::Ranges ranges;
    ranges.swap(ranges_of(req));  // restored below only for a file that is actually sent
    const auto job = find_job(req, res);
    if (!job) return;
    const std::string name = req.matches[2];
    fs::path file;
    switch (svc.artifacts().resolve(job->id, name, file)) {
      case jobs::ArtifactStore::Lookup::InvalidName:
        return send_problem(res, 400, our_type("invalid-output-name"), "Invalid output name",
                            "output names are relative paths inside the job's directory, without "
                            "'.', '..', empty or hidden segments",
                            req.path);
      case jobs::ArtifactStore::Lookup::NotFound:
        return send_problem(res, 404, our_type("no-such-output"), "No such output",
                            "job " + job->id + " has no output '" + loggable(name) + "'", req.path);
      case jobs::ArtifactStore::Lookup::Found: break;
    }
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    const auto mtime = fs::last_write_time(file, ec);
    if (ec)
      return send_problem(res, 404, our_type("no-such-output"), "No such output",
                          "output '" + loggable(name) + "' vanished", req.path);
    const auto ticks = static_cast<long long>(mtime.time_since_epoch().count());
    char etag[64];
    std::snprintf(etag, sizeof etag, "\"%llx-%llx\"", static_cast<unsigned long long>(size),
                  static_cast<unsigned long long>(ticks));
    res.set_header("ETag", etag);
    res.set_header("Accept-Ranges", "bytes");
    res.set_header("Cache-Control", "no-cache");
    res.set_header("Content-Disposition",
                   "attachment; filename=\"" + file.filename().string() + "\"");
    if (req.get_header_value("If-None-Match") == etag) {
      res.status = 304;
      return;
    }
    const std::string media = jobs::media_type_for(file);
    const auto slen = static_cast<ssize_t>(size);
    // 0.11.4 writes a wrong total ("bytes 0-5/0") into multipart/byteranges parts; a server may
    // ignore Range, so several ranges get the whole file instead.
    if (ranges.size() > 1) ranges.clear();
    for (auto& r : ranges) {  // normalise to explicit [first, last] within the file, or 416
      ssize_t first = r.first, last = r.second;
      if (first < 0) {  // suffix "-N": the last N bytes
        if (last <= 0) first = slen;  // unsatisfiable
        else first = std::max<ssize_t>(0, slen - last), last = slen - 1;
      } else if (last < 0 || last >= slen) {
        last = slen - 1;
      }
      if (first >= slen || last < first) {
        res.set_header("Content-Range", "bytes */" + std::to_string(size));
        res.headers.erase("ETag");
        return send_problem(res, 416, our_type("range-not-satisfiable"), "Range not satisfiable",
                            "the file has " + std::to_string(size) + " bytes", req.path);
      }
      r = {first, last};
    }
    if (size == 0) return res.set_content("", media);
    auto in = std::make_shared<std::ifstream>(file, std::ios::binary);
    if (!*in)
      return send_problem(res, 404, our_type("no-such-output"), "No such output",
                          "output '" + loggable(name) + "' cannot be read", req.path);
    ranges_of(req) = std::move(ranges);
    auto buffer = std::make_shared<std::vector<char>>(64 * 1024);
    res.set_content_provider(
        static_cast<size_t>(size), media,
        [in, buffer](size_t offset, size_t length, httplib::DataSink& sink) {
          in->clear();
          in->seekg(static_cast<std::streamoff>(offset));
          in->read(buffer->data(), static_cast<std::streamsize>(std::min(length, buffer->size())));
          const auto got = in->gcount();
          if (got <= 0) return false;  // the file shrank: abort the response
          return sink.write(buffer->data(), static_cast<size_t>(got));
        });
  }

  ServiceFacts facts() {
    ServiceFacts f;
    f.limits = svc.limits();
    f.workers = workers.configured;
    f.workers_alive = workers.alive ? workers.alive() : 0;
    f.workers_busy = workers.busy ? workers.busy() : 0;
    f.threads_per_job = workers.threads_per_job;
    f.http_threads = opt.http_threads;
    f.auth_required = opt.tokens.enabled();
    const auto c = svc.counts();
    f.queued = c.accepted;
    f.running = c.running;
    return f;
  }

  void health(const Request&, Response& res) {
    json h = {{"status", "ok"}};
    bool ok = true;
    try {
      const auto c = svc.counts();
      h["jobs"] = {{"accepted", c.accepted}, {"running", c.running}};
    } catch (const std::exception&) {
      ok = false;
      h["store"] = "unavailable";
    }
    const int alive = workers.alive ? workers.alive() : 0;
    h["workers"] = {{"configured", workers.configured}, {"alive", alive},
                    {"busy", workers.busy ? workers.busy() : 0}};
    if (alive < workers.configured) ok = false;
    if (!ok) h["status"] = "unavailable";
    send_json(res, ok ? 200 : 503, h);
  }

  // ---------------------------------------------------------------------------------------
  void install() {
    const int threads = std::max(4, opt.http_threads);
    http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
    http.set_keep_alive_timeout(std::max(1, opt.keep_alive_seconds));
    http.set_keep_alive_max_count(20);
    http.set_read_timeout(5, 0);
    http.set_write_timeout(5, 0);
    http.set_payload_max_length(svc.limits().max_body_bytes);

    http.set_pre_routing_handler([this](const Request& req, Response& res) { return gate(req, res); });
    http.set_expect_100_continue_handler([this](const Request& req, Response& res) {
      return gate(req, res) == Handled::Handled ? res.status : 100;
    });
    http.set_exception_handler([this](const Request& req, Response& res, std::exception_ptr ep) {
      std::string what = "unknown exception";
      bool store_down = false;
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const jobs::StoreError& e) {
        what = e.what();
        store_down = true;
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      // the detail stays in the log; the client gets a problem document, never e.what()
      jobs::log_line("http", "error in " + req.method + " " + loggable(req.path) + ": " + loggable(what));
      ranges_of(req).clear();
      res.headers.clear();
      if (store_down) {
        res.set_header("Retry-After", "10");
        return send_problem(res, 503, our_type("store-unavailable"), "Service unavailable",
                            "the job store cannot be used right now; retry later", req.path);
      }
      send_problem(res, 500, our_type("internal-error"), "Internal server error",
                   "the request failed inside the service; its log has the details", req.path);
    });
    // Fills in a problem document for errors the library produced itself (unknown route,
    // malformed request or Range header, payload limit); never replaces one of ours.
    http.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
      if (res.content_provider_) return Handled::Unhandled;
      if (!res.body.empty()) return Handled::Handled;
      struct Known { int status; const char* type; const char* title; const char* detail; };
      static const Known known[] = {
          {400, "bad-request", "Bad request", "the request could not be parsed"},
          {404, "not-found", "Not found", "no such resource; see /openapi.json"},
          {405, "method-not-allowed", "Method not allowed", "this resource does not support the method"},
          {413, "payload-too-large", "Payload too large", "the request body exceeds the limit"},
          {414, "uri-too-long", "URI too long", "the request target is too long"},
          {416, "range-not-satisfiable", "Range not satisfiable", "invalid Range header"},
      };
      // Handled: the library then sets Content-Length (ranges were cleared on every error path).
      for (const auto& k : known)
        if (k.status == res.status) {
          send_problem(res, k.status, our_type(k.type), k.title, k.detail, req.path);
          return Handled::Handled;
        }
      send_problem(res, res.status, our_type("error"), "Error", "the request failed", req.path);
      return Handled::Handled;
    }));
    http.set_logger([](const Request& req, const Response& res) {
      char ms[32] = "-";
      if (t_timed) {
        std::snprintf(ms, sizeof ms, "%.1fms",
                      std::chrono::duration<double, std::milli>(Clock::now() - t_start).count());
        t_timed = false;
      }
      const size_t bytes = res.body.empty() ? res.content_length_ : res.body.size();
      jobs::log_line("http", req.remote_addr + " \"" + req.method + " " + loggable(req.path) + "\" " +
                                 std::to_string(res.status) + " " + std::to_string(bytes) + "B " + ms);
    });

    auto doc = [this](json (*make)(const std::string&)) {
      return [this, make](const Request& req, Response& res) { send_json(res, 200, make(base(req))); };
    };
    http.Get("/", doc(&landing_page));
    http.Get("/conformance", [](const Request&, Response& res) { send_json(res, 200, conformance()); });
    http.Get("/processes", doc(&process_list));
    http.Get("/processes/([^/]+)", [this](const Request& req, Response& res) {
      if (std::string(req.matches[1]) != jobs::JobService::kProcessId)
        return send_problem(res, 404, ogc_type("no-such-process"), "No such process",
                            "process " + loggable(req.matches[1]) + " does not exist", req.path);
      send_json(res, 200, process_description(base(req)));
    });
    http.Post("/processes/([^/]+)/execution",
              [this](const Request& req, Response& res) { submit(req, res); });
    http.Get("/jobs", [this](const Request& req, Response& res) { list_jobs(req, res); });
    http.Get("/jobs/([^/]+)", [this](const Request& req, Response& res) { job_status(req, res); });
    http.Delete("/jobs/([^/]+)", [this](const Request& req, Response& res) { dismiss(req, res); });
    http.Get("/jobs/([^/]+)/results", [this](const Request& req, Response& res) { results(req, res); });
    http.Get("/jobs/([^/]+)/outputs", [this](const Request& req, Response& res) { outputs(req, res); });
    http.Get("/jobs/([^/]+)/outputs/(.+)",
             [this](const Request& req, Response& res) { download(req, res); });
    http.Get("/health", [this](const Request& req, Response& res) { health(req, res); });
    http.Get("/service-info", [this](const Request& req, Response& res) {
      send_json(res, 200, service_info(base(req), facts()));
    });
    http.Get("/openapi.json", [this](const Request& req, Response& res) {
      res.status = 200;
      res.set_content(to_text(openapi(base(req), opt.tokens.enabled())),
                      "application/vnd.oai.openapi+json;version=3.1");
    });
  }
};

HttpServer::HttpServer(jobs::JobService& service, ServerOptions options, WorkerFacts workers)
    : impl_(std::make_unique<Impl>(service, std::move(options), std::move(workers))) {}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind() {
  auto& i = *impl_;
  i.port = i.opt.port == 0 ? i.http.bind_to_any_port(i.opt.host)
                           : (i.http.bind_to_port(i.opt.host, i.opt.port) ? i.opt.port : -1);
  if (i.port < 0)
    throw std::runtime_error("cannot listen on " + i.opt.host + ":" + std::to_string(i.opt.port));
  i.http.widen_backlog(512);
  return i.port;
}

bool HttpServer::listen() {
  impl_->listening = true;
  const bool ok = impl_->http.listen_after_bind();
  impl_->listen_returned = true;
  return ok;
}

int HttpServer::start() {
  const int p = bind();
  impl_->thread = std::thread([this] { listen(); });
  while (!impl_->http.is_running() && !impl_->listen_returned)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return p;
}

void HttpServer::stop() {
  auto& i = *impl_;
  if (i.listening) {
    // stop() only takes once listen_after_bind() has set is_running; repeat until it returned.
    while (!i.listen_returned) {
      i.http.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  if (i.thread.joinable()) i.thread.join();
}

int HttpServer::port() const { return impl_->port; }

}  // namespace sphdrop::server
