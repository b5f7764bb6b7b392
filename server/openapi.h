// The OpenAPI document (/openapi.json): the paths come from the route table, the shared schemas
// (run configuration, statusInfo, exception, ...) from here. The helpers build the pieces that
// route descriptions repeat.
#pragma once

#include "server/route_table.h"

#include <nlohmann/json.hpp>

#include <string>

namespace sphdrop::server {

using nlohmann::json;

/// The media type of the document, as the landing page's service-desc link announces it.
extern const char* const kOpenApiMediaType;

json openapi(const std::string& base, bool auth_required, const RouteTable& routes);

namespace oas {
/// {"$ref": "#/components/schemas/<name>"}
json ref(const std::string& schema_name);
/// A Response Object with an application/json body of the given schema.
json json_response(const std::string& description, const json& schema);
/// A Response Object with an application/problem+json exception body.
json problem(const std::string& description);
/// The path parameters {jobID} and {processID}.
json job_id_parameter();
json process_id_parameter();
/// An optional query parameter with a schema.
json query_parameter(const std::string& name, const json& schema, const std::string& description = "");
}  // namespace oas

}  // namespace sphdrop::server
