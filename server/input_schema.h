// The run configuration's schema as the service publishes it: config::json_schema() (JSON
// Schema 2020-12, the one table of parameters) without what HTTP clients may not send
// (initial.from_checkpoint: a server-side path), and converted to an OpenAPI 3.0 Schema Object
// for the process description and /openapi.json (OGC API - Processes 1.0 and OpenAPI 3.0 use
// `nullable`, boolean `exclusiveMinimum`, no type arrays).
#pragma once

#include <nlohmann/json.hpp>

namespace sphdrop::server {

using nlohmann::json;

/// config::json_schema() without the inputs the service refuses (JSON Schema 2020-12).
json service_input_schema();

/// The same document as an OpenAPI 3.0 Schema Object.
json service_input_schema_oas30();

/// Converts a JSON Schema (the subset config::json_schema() and our documents use) into an
/// OpenAPI 3.0 Schema Object: ["T", "null"] -> type T, nullable; several types -> anyOf;
/// numeric exclusiveMinimum/Maximum -> minimum/maximum with a boolean; const -> enum;
/// examples -> example; $schema, $id and $comment dropped. Recurses into subschemas.
json to_openapi30(const json& json_schema);

}  // namespace sphdrop::server
