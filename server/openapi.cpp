#include "server/openapi.h"

#include "server/input_schema.h"
#include "server/http_util.h"

namespace sphdrop::server {

const char* const kOpenApiMediaType = "application/vnd.oai.openapi+json;version=3.0";

namespace oas {

json ref(const std::string& name) { return json{{"$ref", "#/components/schemas/" + name}}; }

json json_response(const std::string& description, const json& schema) {
  return json{{"description", description}, {"content", {{kJson, {{"schema", schema}}}}}};
}

json problem(const std::string& description) {
  return json{{"description", description},
              {"content", {{kProblem, {{"schema", ref("exception")}}}}}};
}

json job_id_parameter() {
  return {{"name", "jobID"}, {"in", "path"}, {"required", true},
          {"schema", {{"type", "string"}, {"pattern", "^[0-9a-f]{16}$"}}}};
}

json process_id_parameter() {
  return {{"name", "processID"}, {"in", "path"}, {"required", true},
          {"schema", {{"type", "string"}, {"enum", json::array({"sph-drop"})}}}};
}

json query_parameter(const std::string& name, const json& schema, const std::string& description) {
  json p = {{"name", name}, {"in", "query"}, {"schema", schema}};
  if (!description.empty()) p["description"] = description;
  return p;
}

}  // namespace oas

namespace {

/// The schemas that operations refer to with #/components/schemas/<name>.
json component_schemas() {
  using oas::ref;
  const json run_schema = service_input_schema_oas30();
  return {
      {"runConfiguration", run_schema},
      {"execute",
       {{"type", "object"},
        {"required", json::array({"inputs"})},
        {"properties",
         {{"inputs", ref("runConfiguration")},
          {"tags", {{"type", "object"}, {"additionalProperties", {{"type", "string"}}}}},
          {"outputs", {{"type", "object"}, {"description", "accepted and ignored: every output is produced"}}},
          {"response", {{"type", "string"}, {"enum", json::array({"document"})}}}}},
        {"additionalProperties", false}}},
      {"statusInfo",
       {{"type", "object"},
        {"required", {"jobID", "status", "type"}},
        {"properties",
         {{"jobID", {{"type", "string"}}},
          {"processID", {{"type", "string"}}},
          {"type", {{"type", "string"}, {"enum", json::array({"process"})}}},
          {"status", {{"type", "string"},
                      {"enum", {"accepted", "running", "successful", "failed", "dismissed"}}}},
          {"message", {{"type", "string"}}},
          {"created", {{"type", "string"}, {"format", "date-time"}}},
          {"started", {{"type", "string"}, {"format", "date-time"}}},
          {"finished", {{"type", "string"}, {"format", "date-time"}}},
          {"updated", {{"type", "string"}, {"format", "date-time"}}},
          {"progress", {{"type", "integer"}, {"minimum", 0}, {"maximum", 100}}},
          {"eta_seconds", {{"type", "integer"}}},
          {"queue_position", {{"type", "integer"}, {"minimum", 1},
                              {"description", "accepted jobs: 1 is the next to start"}}},
          {"sim", {{"type", "object"},
                   {"description", "phase (deformation or run), phase_step, phase_steps, step, "
                                   "total_steps, time, energies, steps_per_second"}}},
          {"tags", {{"type", "object"}}},
          {"failure", {{"type", "object"},
                       {"properties", {{"kind", {{"type", "string"},
                                                 {"enum", {"input", "numerical", "resource",
                                                           "timeout", "internal"}}}},
                                       {"reason", {{"type", "string"}}}}}}},
          {"links", {{"type", "array"}, {"items", ref("link")}}}}}}},
      {"jobList",
       {{"type", "object"},
        {"properties", {{"jobs", {{"type", "array"}, {"items", ref("statusInfo")}}},
                        {"links", {{"type", "array"}, {"items", ref("link")}}}}}}},
      {"outputList",
       {{"type", "object"},
        {"properties",
         {{"outputs", {{"type", "array"}, {"items", {{"type", "object"}}}}},
          {"links", {{"type", "array"}, {"items", ref("link")}}}}}}},
      {"link",
       {{"type", "object"},
        {"required", json::array({"href"})},
        {"properties", {{"href", {{"type", "string"}}},
                        {"rel", {{"type", "string"}}},
                        {"type", {{"type", "string"}}},
                        {"title", {{"type", "string"}}}}}}},
      {"exception",
       {{"type", "object"},
        {"required", json::array({"type"})},
        {"properties", {{"type", {{"type", "string"}}},
                        {"title", {{"type", "string"}}},
                        {"status", {{"type", "integer"}}},
                        {"detail", {{"type", "string"}}},
                        {"instance", {{"type", "string"}}},
                        {"errors", {{"type", "array"},
                                    {"items", {{"type", "object"},
                                               {"properties", {{"pointer", {{"type", "string"}}},
                                                               {"detail", {{"type", "string"}}}}}}}}}}}}},
  };
}

}  // namespace

json openapi(const std::string& base, bool auth_required, const RouteTable& routes) {
  json schemas = component_schemas();
  json doc = {{"openapi", "3.0.3"},
              {"info", {{"title", "sphdrop - OGC API - Processes"}, {"version", SPHDROP_VERSION}}},
              {"servers", json::array({{{"url", base}}})},
              {"paths", routes.openapi_paths()},
              {"components", {{"schemas", schemas}}}};
  if (auth_required) {
    doc["components"]["securitySchemes"] = {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}};
    doc["security"] = json::array({{{"bearer", json::array()}}});
  }
  return doc;
}

}  // namespace sphdrop::server
