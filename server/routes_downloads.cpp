// Route group: downloads of a job's output files (GET /jobs/{jobID}/outputs/{name}), streamed
// from disk with ETag, If-None-Match and a single Range.
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/openapi.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace sphdrop::server {

namespace {

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

/// Normalises single ranges to explicit [first, last] inside a file of `size` bytes; false when
/// one is unsatisfiable. 0.11.4 writes a wrong total ("bytes 0-5/0") into multipart/byteranges
/// parts; a server may ignore Range, so several ranges get the whole file instead.
bool normalise_ranges(httplib::Ranges& ranges, std::uintmax_t size) {
  const auto slen = static_cast<ssize_t>(size);
  if (ranges.size() > 1) ranges.clear();
  for (auto& r : ranges) {
    ssize_t first = r.first, last = r.second;
    if (first < 0) {  // suffix "-N": the last N bytes
      if (last <= 0) first = slen;  // unsatisfiable
      else first = std::max<ssize_t>(0, slen - last), last = slen - 1;
    } else if (last < 0 || last >= slen) {
      last = slen - 1;
    }
    if (first >= slen || last < first) return false;
    r = {first, last};
  }
  return true;
}

void download(ApiContext& ctx, const Request& req, Response& res) {
  httplib::Ranges ranges;
  ranges.swap(ranges_of(req));  // restored below only for a file that is actually sent
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  const std::string name = req.matches[2];
  fs::path file;
  switch (ctx.svc.artifacts().resolve(job->id, name, file)) {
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
  res.set_header("Content-Disposition", "attachment; filename=\"" + file.filename().string() + "\"");
  if (req.get_header_value("If-None-Match") == etag) {
    res.status = 304;
    return;
  }
  const std::string media = jobs::media_type_for(file);
  if (!normalise_ranges(ranges, size)) {
    res.set_header("Content-Range", "bytes */" + std::to_string(size));
    res.headers.erase("ETag");
    return send_problem(res, 416, our_type("range-not-satisfiable"), "Range not satisfiable",
                        "the file has " + std::to_string(size) + " bytes", req.path);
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

}  // namespace

void add_download_routes(ApiContext& ctx) {
  ctx.routes.add(
      Route::get("/jobs/{jobID}/outputs/{name:.+}", "getOutput",
                 "Download one output (streamed; Range supported)")
          .parameter(oas::job_id_parameter())
          .parameter({{"name", "name"}, {"in", "path"}, {"required", true},
                      {"schema", {{"type", "string"}}},
                      {"description", "relative name, may contain '/'"}})
          .response("200", {{"description", "the file"}})
          .response("206", {{"description", "partial content"}})
          .response("400", oas::problem("invalid output name"))
          .response("404", oas::problem("no-such-job or no such output"))
          .response("410", oas::problem("the job was removed"))
          .response("416", oas::problem("range not satisfiable"))
          .handled_by(with_context(ctx, &download)));
}

}  // namespace sphdrop::server
