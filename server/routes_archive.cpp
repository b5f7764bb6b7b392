// Route group: GET /jobs/{jobID}/outputs.zip, every output of a job in one ZIP archive
// (jobs/output_archive.h), built into a hidden temporary file of the job's folder, unlinked as
// soon as it is open and streamed from there. At most two archives are built at once.
#include "server/api_context.h"
#include "server/http_util.h"
#include "server/openapi.h"

#include "jobs/output_archive.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

namespace sphdrop::server {

namespace {

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

constexpr int kMaxArchivesAtOnce = 2;

/// Counts an archive being built for as long as it lives.
struct BuildSlot {
  std::atomic<int>& count;
  bool taken;
  explicit BuildSlot(std::atomic<int>& c) : count(c), taken(++c <= kMaxArchivesAtOnce) {}
  ~BuildSlot() { --count; }
};

std::string temporary_name() {
  std::random_device rd;
  char name[64];
  std::snprintf(name, sizeof name, ".outputs-%08x%08x.zip.tmp", rd(), rd());
  return name;
}

void archive(ApiContext& ctx, const Request& req, Response& res) {
  ranges_of(req).clear();  // rebuilt per request: no byte ranges across two builds
  const auto job = ctx.find_job(req, res);
  if (!job) return;
  const fs::path dir = ctx.svc.artifacts().job_dir(job->id);
  const fs::path tmp = dir / temporary_name();
  jobs::ArchiveResult built;
  {
    BuildSlot slot(ctx.archives_in_flight);
    if (!slot.taken) {
      res.set_header("Retry-After", "5");
      return send_problem(res, 503, our_type("busy"), "Busy",
                          "other archives are being built; retry in a few seconds", req.path);
    }
    built = jobs::write_outputs_zip(ctx.svc.artifacts(), job->id, tmp, ctx.svc.limits().max_archive_bytes);
  }
  switch (built.outcome) {
    case jobs::ArchiveResult::Outcome::Empty:
      return send_problem(res, 404, our_type("no-such-output"), "No outputs yet",
                          "job " + job->id + " has no output files yet", req.path);
    case jobs::ArchiveResult::Outcome::TooLarge:
      return send_problem(res, 422, our_type("archive-too-large"), "Archive too large",
                          "the outputs hold " + std::to_string(built.input_bytes) +
                              " bytes, more than this service puts into one archive (" +
                              std::to_string(ctx.svc.limits().max_archive_bytes) +
                              "); download the files from /jobs/" + job->id + "/outputs",
                          req.path);
    case jobs::ArchiveResult::Outcome::Written: break;
  }
  auto in = std::make_shared<std::ifstream>(built.file, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(built.file, ec);
  fs::remove(built.file, ec);  // the open stream keeps it readable; nothing is left behind
  if (!*in) throw std::runtime_error("outputs.zip: cannot reopen the archive");
  res.set_header("Content-Disposition", "attachment; filename=\"" + job->id + "-outputs.zip\"");
  res.set_header("Cache-Control", "no-store");
  auto buffer = std::make_shared<std::vector<char>>(64 * 1024);
  res.set_content_provider(static_cast<size_t>(size), "application/zip",
                           [in, buffer](size_t offset, size_t length, httplib::DataSink& sink) {
                             in->clear();
                             in->seekg(static_cast<std::streamoff>(offset));
                             in->read(buffer->data(), static_cast<std::streamsize>(std::min(length, buffer->size())));
                             const auto got = in->gcount();
                             if (got <= 0) return false;
                             return sink.write(buffer->data(), static_cast<size_t>(got));
                           });
}

}  // namespace

void add_archive_routes(ApiContext& ctx) {
  ctx.routes.add(Route::get("/jobs/{jobID}/outputs.zip", "getOutputsArchive",
                            "Every output file of the job in one ZIP archive (any state)")
                     .parameter(oas::job_id_parameter())
                     .response("200", {{"description", "application/zip"}})
                     .response("404", oas::problem("no-such-job, or no outputs yet"))
                     .response("422", oas::problem("the outputs exceed the archive size limit"))
                     .response("503", oas::problem("busy building other archives; see Retry-After"))
                     .handled_by(with_context(ctx, &archive)));
}

}  // namespace sphdrop::server
