// The JSON documents of the API (OGC API - Processes - Part 1: Core 1.0 shapes, our extras as
// additional properties), built from job records and the run-configuration schema. No HTTP here.
#pragma once

#include "jobs/artifacts.h"
#include "jobs/job.h"
#include "jobs/job_service.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sphdrop::server {

using nlohmann::json;

namespace ogc {
constexpr const char* kExceptions = "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/";
constexpr const char* kRel = "http://www.opengis.net/def/rel/ogc/1.0/";
constexpr const char* kConf = "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/";
}  // namespace ogc

/// What /service-info and /health report about the running service.
struct ServiceFacts {
  jobs::Limits limits;
  int workers = 1, workers_alive = 0, workers_busy = 0, threads_per_job = 1, http_threads = 32;
  long queued = 0, running = 0;
  bool auth_required = false;
  // the HTTP layer's own limits
  std::size_t max_json_depth = 32, max_header_bytes = 64 * 1024, max_header_fields = 100;
  int idle_timeout_seconds = 5, head_timeout_seconds = 10, request_timeout_seconds = 60;
};

json landing_page(const std::string& base);
json conformance();
json process_summary(const std::string& base);
json process_list(const std::string& base);
/// The process description; its `inputs` are generated from config::json_schema().
json process_description(const std::string& base);
json service_info(const std::string& base, const ServiceFacts& facts);

/// The process's outputs: declared in its description, and the only keys of a results document.
struct DeclaredOutput {
  const char* id;
  const char* title;
  const char* media_type;
  const char* file;  // the output file that is this result; nullptr: derived (listing, latest)
};
const std::vector<DeclaredOutput>& declared_outputs();

json status_info(const jobs::JobRecord& job, const std::string& base);
/// The results document of a successful job: a link for each declared output it produced.
json results_document(const jobs::JobRecord& job, const std::vector<jobs::OutputEntry>& outputs,
                      const std::string& base);
json output_entry(const jobs::OutputEntry& e, const std::string& job_href);

/// Percent-encodes a relative output name for use in a URL path (keeps '/').
std::string encode_path(const std::string& name);
std::string encode_query(const std::string& value);

}  // namespace sphdrop::server
